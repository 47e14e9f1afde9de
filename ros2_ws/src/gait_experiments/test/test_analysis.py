"""Analysis of a bag synthesised with a known per-cycle displacement recovers it."""

from __future__ import annotations

import cmath
import json
import math
from pathlib import Path

from gait_experiments.analysis import analyze_bag, se2_relative
from gait_experiments.analysis_figures import analyze_to_dir
from gait_experiments.bag import (
    BagError, BagWriter, default_message, suite_typestore, update_custom_data)
import numpy as np
import pytest
import yaml

STORE = suite_typestore()
T0 = 1_700_000_000_000_000_000
D = (0.3, 0.1, 0.4)          # body-frame displacement per cycle (x, y, theta)
APPROACH = (0.2, 0.0, 0.1)   # what the approach moves (must not count)
START = (1.0, -2.0, 0.7)     # odometry pose at the start
CYCLES, PERIOD, LEAD, T_EXEC0 = 3, 2.0, 1.0, 0.5
OFFSETS = {'j1': 0.01, 'j2': -0.02}
# Odometry comes at 50 Hz, off the cycle boundaries: interpolating a pose between samples
# around a boundary costs up to (speed, about 0.31 per s) x (20 ms) / 4, about 1.6e-3.
TOL = 2.5e-3


def compose(g: tuple[float, float, float], h: tuple[float, float, float]
            ) -> tuple[float, float, float]:
    """SE(2) product g h with complex numbers (a second method, not the code's)."""
    p = complex(g[0], g[1]) + cmath.exp(1j * g[2]) * complex(h[0], h[1])
    return (p.real, p.imag, g[2] + h[2])


def partial(d: tuple[float, float, float], s: float) -> tuple[float, float, float]:
    """Return a point of a wiggly path from the identity (s = 0) to ``d`` (s = 1)."""
    return (d[0] * s + 0.05 * math.sin(2 * math.pi * s), d[1] * s, d[2] * s)


def pose_at(t: float, ds: tuple[tuple[float, float, float], ...] = (D,) * CYCLES
            ) -> tuple[float, float, float]:
    """Body pose at bag time ``t``: rest, approach, cycles (cycle k moves ``ds[k]``), rest."""
    tau = min(max(t - T_EXEC0, 0.0), LEAD + CYCLES * PERIOD)
    if tau <= LEAD:
        return compose(START, partial(APPROACH, tau / LEAD))
    g = compose(START, APPROACH)
    k, rest = divmod(tau - LEAD, PERIOD)
    for i in range(int(min(k, CYCLES))):
        g = compose(g, ds[i])
    return compose(g, partial(ds[int(k)], rest / PERIOD)) if k < CYCLES else g


def command(t: float) -> dict[str, float]:
    return {'j1': math.sin(t), 'j2': math.cos(2 * t)}


def synth_bag(path: Path, *, request: bool = True, prediction_topic: bool = True,
              ds: tuple[tuple[float, float, float], ...] | None = None) -> None:
    """Write a bag of the suite topics for a 3-cycle experiment with known motion."""
    total = LEAD + CYCLES * PERIOD
    custom = {'gait_suite/gait_request': f'cycles: {CYCLES}\nperiod: {PERIOD}\n'} \
        if request else {}
    ser = STORE.serialize_cdr
    with BagWriter(path, max_split_duration=1.0, custom_data=custom) as bag:
        ids = {t: bag.add_topic(t, m) for t, m in (
            ('/joint_commands', 'sensor_msgs/msg/JointState'),
            ('/joint_states', 'sensor_msgs/msg/JointState'),
            ('/odom', 'nav_msgs/msg/Odometry'),
            ('/gait_planner/joint_trajectory', 'trajectory_msgs/msg/JointTrajectory'),
            ('/gait_planner/prediction', 'gait_interfaces/msg/GaitPrediction'),
            ('/gait_executor/state', 'gait_interfaces/msg/ExecutorState'))}
        events: list[tuple[float, str, object]] = []
        point = default_message('trajectory_msgs/msg/JointTrajectoryPoint',
                                time_from_start=default_message(
                                    'builtin_interfaces/msg/Duration', sec=int(total)))
        events.append((0.01, '/gait_planner/joint_trajectory', default_message(
            'trajectory_msgs/msg/JointTrajectory', joint_names=['j1', 'j2'], points=[point])))
        net = (0.0, 0.0, 0.0)
        for k in range(CYCLES):
            net = compose(net, ds[k] if ds else D)
        whole = compose(APPROACH, net)  # the planner's net: from the start, approach included
        if prediction_topic:
            extra = {} if ds is None else {
                'cycles': CYCLES, 'period': PERIOD, 'approach_duration': LEAD,
                'cycle_displacements': np.array(ds, dtype=float).ravel()}
            events.append((0.02, '/gait_planner/prediction', default_message(
                'gait_interfaces/msg/GaitPrediction', fiber_coordinates=['x', 'y', 'theta'],
                net_displacement_per_cycle=np.array(ds[0] if ds else D),
                net_displacement=np.array(whole), **extra)))
        for i in range(int(9.0 * 20)):  # executor state at 20 Hz
            t = i / 20
            tau = t - T_EXEC0
            mode = 1 if 0 <= tau < total else (3 if tau >= total else 0)
            progress = min(max(tau / total, 0.0), 1.0)
            events.append((t + 0.001, '/gait_executor/state', default_message(
                'gait_interfaces/msg/ExecutorState', mode=mode, progress=progress,
                rate_hz=100.0, ticks=i, lateness_p50=1e-4, lateness_p99=5e-4,
                lateness_max=1e-3)))
        for i in range(int(total * 100)):  # commands at 100 Hz during the execution
            t = T_EXEC0 + i / 100
            events.append((t, '/joint_commands', default_message(
                'sensor_msgs/msg/JointState', name=['j1', 'j2'],
                position=np.array(list(command(t).values())))))
        for i in range(int(9.0 * 50)):  # joint states and odometry at 50 Hz, off-grid
            t = i / 50 + 0.007
            q = command(t)
            events.append((t, '/joint_states', default_message(
                'sensor_msgs/msg/JointState', name=['j1', 'j2'],
                position=np.array([q[n] + OFFSETS[n] for n in ('j1', 'j2')]))))
            x, y, th = pose_at(t, ds) if ds else pose_at(t)
            odom = default_message('nav_msgs/msg/Odometry')
            odom.pose.pose.position.x, odom.pose.pose.position.y = x, y
            odom.pose.pose.orientation.z = math.sin(th / 2)
            odom.pose.pose.orientation.w = math.cos(th / 2)
            events.append((t, '/odom', odom))
        for t, topic, msg in sorted(events, key=lambda e: e[0]):
            bag.write(ids[topic], T0 + int(t * 1e9), ser(msg, msg.__msgtype__))


@pytest.fixture(scope='module')
def bag_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp('analysis') / 'experiment'
    synth_bag(path)
    return path


def test_recovers_the_known_displacement_per_cycle(bag_dir: Path) -> None:
    result = analyze_bag(bag_dir)
    assert result.cycle_source == 'gait_request'
    assert len(result.cycles) == CYCLES
    for k, cycle in enumerate(result.cycles):
        assert cycle.t_start == pytest.approx(T_EXEC0 + LEAD + k * PERIOD, abs=1e-6)
        assert cycle.predicted == pytest.approx(D)
        assert cycle.measured == pytest.approx(D, abs=TOL)
        assert cycle.difference == pytest.approx((0, 0, 0), abs=TOL)
    net = (0.0, 0.0, 0.0)
    for _ in range(CYCLES):
        net = compose(net, D)
    assert result.measured_net == pytest.approx(net, abs=2 * TOL)
    assert result.predicted_net == pytest.approx(net)
    assert result.net_relative_error < 0.01
    # Whole execution (approach included): the prediction's net vs odometry over it.
    whole = compose(APPROACH, net)
    assert result.predicted_execution_net == pytest.approx(whole)
    assert result.measured_execution_net == pytest.approx(whole, abs=2 * TOL)


def test_joint_tracking_and_timing(bag_dir: Path) -> None:
    result = analyze_bag(bag_dir)
    joints = {j.name: j for j in result.joints}
    for name, offset in OFFSETS.items():
        # measured = commanded + offset, so RMS and max of the error are |offset|
        assert joints[name].rms == pytest.approx(abs(offset), abs=2e-4)
        assert joints[name].max == pytest.approx(abs(offset), abs=5e-4)
    assert result.executor['lateness_p99'] == pytest.approx(5e-4)
    assert result.command_intervals['rate_hz'] == pytest.approx(100.0, rel=1e-3)


def test_explicit_cycles_and_period_without_request(tmp_path: Path) -> None:
    path = tmp_path / 'bare'
    synth_bag(path, request=False)
    result = analyze_bag(path, cycles=CYCLES, period=PERIOD)
    assert [c.measured for c in result.cycles] == [pytest.approx(D, abs=TOL)] * CYCLES
    fallback = analyze_bag(path)  # neither cycles nor period known: one cycle, a warning
    assert fallback.cycle_source == 'default' and len(fallback.cycles) == 1
    assert any('cycles unknown' in w for w in fallback.warnings)
    equal = analyze_bag(path, cycles=CYCLES)  # period unknown: equal cycles, no approach
    assert len(equal.cycles) == CYCLES
    assert any('period unknown' in w for w in equal.warnings)
    with pytest.raises(BagError, match='cycles must be >= 1'):
        analyze_bag(path, cycles=0)


def test_prediction_and_request_added_to_the_bag_afterwards(tmp_path: Path) -> None:
    """The planner publishes no prediction topic: the demo stores it in custom_data."""
    path = tmp_path / 'annotated'
    synth_bag(path, request=False, prediction_topic=False)
    assert analyze_bag(path).cycles[0].predicted == ()
    net = (0.0, 0.0, 0.0)
    for _ in range(CYCLES):
        net = compose(net, D)
    update_custom_data(path, {
        'gait_suite/gait_request': yaml.safe_dump({'cycles': CYCLES, 'period': PERIOD}),
        'gait_suite/prediction': yaml.safe_dump({
            'fiber_coordinates': ['x', 'y', 'theta'],
            'net_displacement_per_cycle': list(D),
            'net_displacement': list(compose(APPROACH, net))})})
    result = analyze_bag(path)
    assert [c.predicted for c in result.cycles] == [pytest.approx(D)] * CYCLES
    assert [c.measured for c in result.cycles] == [pytest.approx(D, abs=TOL)] * CYCLES
    assert result.predicted_net == pytest.approx(net)
    assert result.measured_execution_net == pytest.approx(result.predicted_execution_net,
                                                          abs=2 * TOL)


def test_se2_relative_against_complex_numbers() -> None:
    g, h = (0.4, -1.2, 2.5), (0.3, 0.7, -0.9)
    assert se2_relative(g, compose(g, h)) == pytest.approx(h)


def test_summary_and_figures(bag_dir: Path, tmp_path: Path) -> None:
    out = tmp_path / 'report'
    result = analyze_to_dir(bag_dir, out)
    names = sorted(Path(f).name for f in result.figures)
    assert names == sorted(f'{s}.{e}' for s in ('joint_tracking', 'body_path',
                                                'cycle_displacement') for e in ('png', 'svg'))
    for figure in result.figures:
        head = Path(figure).read_bytes()[:100]
        assert head.startswith(b'\x89PNG') if figure.endswith('.png') else b'<svg' in head \
            or b'<?xml' in head
    summary = json.loads((out / 'summary.json').read_text())
    assert [c['measured'] for c in summary['cycles']] == [pytest.approx(list(D), abs=TOL)] * 3


def test_each_cycle_has_its_own_prediction_when_the_planner_gives_it(tmp_path: Path) -> None:
    """A system with momentum does not repeat its first cycle: compare cycle by cycle."""
    ds = ((0.1, 0.0, 0.2), (0.25, 0.05, 0.35), (0.4, 0.1, 0.5))
    path = tmp_path / 'momentum'
    synth_bag(path, request=False, ds=ds)
    result = analyze_bag(path)
    assert result.cycle_source == 'prediction'
    assert len(result.cycles) == CYCLES
    for k, cycle in enumerate(result.cycles):
        assert cycle.t_start == pytest.approx(T_EXEC0 + LEAD + k * PERIOD, abs=1e-6)
        assert cycle.predicted == pytest.approx(ds[k])
        assert cycle.measured == pytest.approx(ds[k], abs=TOL)
    net = (0.0, 0.0, 0.0)
    for d in ds:
        net = compose(net, d)
    assert result.predicted_net == pytest.approx(net)
    assert result.measured_net == pytest.approx(net, abs=2 * TOL)


def test_odometry_between_sparse_samples_follows_the_twist() -> None:
    """
    A body speeding up on a circle, odometry every 0.1 s with its twist: the pose between.

    Heading ``theta(t) = w t + a t^2 / 2`` on a circle of radius R: body velocity
    ``(R theta', 0, theta')``. The interpolant of poses and twists is compared with the circle
    itself; the same samples without their twist (the geodesic at constant speed, exact only
    for a constant body velocity) are 100x worse.
    """
    from gait_experiments.analysis import _odom_pose, Series

    w, a, R = 1.5, 2.0, 0.8

    def theta(t: float) -> float:
        return w * t + 0.5 * a * t * t

    def exact(t: float) -> np.ndarray:
        return np.array([R * math.sin(theta(t)), R * (1 - math.cos(theta(t))), theta(t)])

    ts = np.arange(0.0, 2.0, 0.1)
    poses = np.array([exact(t) for t in ts])
    quat = np.array([(0.0, 0.0, math.sin(theta(t) / 2), math.cos(theta(t) / 2)) for t in ts])
    rate = w + a * ts
    linear_twist = np.stack([R * rate, 0 * ts, 0 * ts], 1)   # body frame: forward
    angular_twist = np.stack([0 * ts, 0 * ts, rate], 1)
    series = Series(odom_t=ts, odom=poses, odom_quat=quat, odom_linear=linear_twist,
                    odom_angular=angular_twist)
    linear = Series(odom_t=ts, odom=poses, odom_quat=quat,
                    odom_linear=np.zeros_like(linear_twist),
                    odom_angular=np.zeros_like(angular_twist))
    for t in (0.05, 0.73, 1.41):
        err = np.max(np.abs(_odom_pose(series, t) - exact(t)))
        err_linear = np.max(np.abs(_odom_pose(linear, t) - exact(t)))
        assert err < 1e-4
        assert err_linear > 100 * err
