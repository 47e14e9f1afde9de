"""
Analysis of SO(3) and SO(2) experiments: measured and predicted motion in the fiber group.

The bags are synthesised as the mock bridge publishes such robots (orientation quaternion,
twist = body angular velocity). The expected displacements come from scipy's rotations
(``Rotation``: quaternions, rotation vectors, intrinsic Z-Y-X Euler angles), a second
method independent of gait_mechanics.lie, which the analysis uses.
"""

from __future__ import annotations

from pathlib import Path

from gait_experiments.analysis import analyze_bag
from gait_experiments.bag import BagWriter, default_message, suite_typestore
import numpy as np
import pytest
from scipy.spatial.transform import Rotation
import yaml

STORE = suite_typestore()
T0 = 1_700_000_000_000_000_000
CYCLES, PERIOD, LEAD, T_EXEC0 = 3, 2.0, 1.0, 0.5
TOTAL = LEAD + CYCLES * PERIOD
#: Body angular velocity (rad/s) during the approach and during each cycle.
W_APPROACH = np.array([0.05, 0.0, 0.1])
W_CYCLES = (np.array([0.1, 0.2, 0.3]), np.array([-0.2, 0.1, 0.25]), np.array([0.3, -0.1, 0.1]))
START = Rotation.from_euler('ZYX', [0.4, -0.3, 0.2])
# 50 Hz odometry with its twist. The angular velocity jumps at the cycle boundaries, where
# the analysis interpolates a pose between two samples 20 ms apart: up to about
# (jump, 0.5 rad/s) x (20 ms) / 4 = 2.5e-3 (as for test_analysis.py's SE(2) bag).
TOL = 2.5e-3


def abg(rotation: Rotation) -> np.ndarray:
    """Return (alpha, beta, gamma) with R = Rz(gamma) Ry(beta) Rx(alpha)."""
    return rotation.as_euler('ZYX')[::-1]


def orientation(t: float, ws: tuple[np.ndarray, ...], start: Rotation,
                w_approach: np.ndarray) -> tuple[Rotation, np.ndarray]:
    """Return the orientation and the body angular velocity at bag time ``t``."""
    tau = min(max(t - T_EXEC0, 0.0), TOTAL)
    moving = 0.0 < t - T_EXEC0 < TOTAL
    if tau <= LEAD:
        return start * Rotation.from_rotvec(w_approach * tau), w_approach * moving
    rot = start * Rotation.from_rotvec(w_approach * LEAD)
    k, rest = divmod(tau - LEAD, PERIOD)
    for i in range(int(min(k, CYCLES))):
        rot = rot * Rotation.from_rotvec(ws[i] * PERIOD)
    if k >= CYCLES:
        return rot, np.zeros(3)
    return rot * Rotation.from_rotvec(ws[int(k)] * rest), ws[int(k)] * moving


def synth_bag(path: Path, coords: list[str], ws: tuple[np.ndarray, ...],
              predicted: list[list[float]], start: Rotation = START,
              w_approach: np.ndarray = W_APPROACH) -> None:
    """Write an experiment of CYCLES cycles whose odometry turns as ``ws`` says."""
    predicted = [[float(v) for v in row] for row in predicted]
    custom = {
        'gait_suite/gait_request': yaml.safe_dump({'cycles': CYCLES, 'period': PERIOD}),
        'gait_suite/prediction': yaml.safe_dump({
            'fiber_coordinates': coords, 'net_displacement_per_cycle': predicted[0],
            'net_displacement': [0.0] * len(coords), 'cycles': CYCLES, 'period': PERIOD,
            'approach_duration': LEAD,
            'cycle_displacements': [v for row in predicted for v in row]})}
    ser = STORE.serialize_cdr
    with BagWriter(path, custom_data=custom) as bag:
        ids = {t: bag.add_topic(t, m) for t, m in (
            ('/odom', 'nav_msgs/msg/Odometry'),
            ('/gait_planner/joint_trajectory', 'trajectory_msgs/msg/JointTrajectory'),
            ('/gait_executor/state', 'gait_interfaces/msg/ExecutorState'))}
        events: list[tuple[float, str, object]] = []
        point = default_message('trajectory_msgs/msg/JointTrajectoryPoint',
                                time_from_start=default_message(
                                    'builtin_interfaces/msg/Duration', sec=int(TOTAL)))
        events.append((0.01, '/gait_planner/joint_trajectory', default_message(
            'trajectory_msgs/msg/JointTrajectory', joint_names=['j1', 'j2'], points=[point])))
        for i in range(int(9.0 * 20)):
            t = i / 20
            tau = t - T_EXEC0
            mode = 1 if 0 <= tau < TOTAL else (3 if tau >= TOTAL else 0)
            events.append((t + 0.001, '/gait_executor/state', default_message(
                'gait_interfaces/msg/ExecutorState', mode=mode,
                progress=min(max(tau / TOTAL, 0.0), 1.0))))
        for i in range(int(9.0 * 50)):
            t = i / 50 + 0.007
            rot, w = orientation(t, ws, start, w_approach)
            odom = default_message('nav_msgs/msg/Odometry')
            q = odom.pose.pose.orientation
            q.x, q.y, q.z, q.w = (float(v) for v in rot.as_quat())
            a = odom.twist.twist.angular
            a.x, a.y, a.z = (float(v) for v in w)
            events.append((t, '/odom', odom))
        for t, topic, msg in sorted(events, key=lambda e: e[0]):
            bag.write(ids[topic], T0 + int(t * 1e9), ser(msg, msg.__msgtype__))


def test_so3_cycles_are_measured_and_composed_in_so3(tmp_path: Path) -> None:
    expected = [abg(Rotation.from_rotvec(w * PERIOD)) for w in W_CYCLES]
    path = tmp_path / 'so3'
    synth_bag(path, ['alpha', 'beta', 'gamma'], W_CYCLES, [list(e) for e in expected])
    result = analyze_bag(path)
    assert result.fiber_coordinates == ('alpha', 'beta', 'gamma')
    assert len(result.cycles) == CYCLES
    for cycle, exp in zip(result.cycles, expected, strict=True):
        assert cycle.measured == pytest.approx(exp, abs=TOL)
        assert cycle.difference == pytest.approx([0.0] * 3, abs=TOL)
    net = Rotation.identity()
    for w in W_CYCLES:
        net = net * Rotation.from_rotvec(w * PERIOD)
    assert result.predicted_net == pytest.approx(abg(net), abs=1e-12)
    assert result.measured_net == pytest.approx(abg(net), abs=TOL)
    assert result.net_relative_error is not None and result.net_relative_error < 5e-3
    # The whole execution, approach included, from the odometry.
    whole = Rotation.from_rotvec(W_APPROACH * LEAD) * net
    assert result.measured_execution_net == pytest.approx(abg(whole), abs=TOL)


@pytest.mark.parametrize('lock_at', [LEAD + PERIOD, LEAD + PERIOD + 0.003])
def test_so3_cycle_boundary_at_gimbal_lock(tmp_path: Path, lock_at: float) -> None:
    """
    A sim_rr_pivot-like run with beta = pi/2 at the boundary of cycles 1 and 2.

    A steady body angular velocity, so the boundary pose lies between two odometry samples
    20 ms apart, 7 and 13 ms from the lock.

    The Euler angles' rates are singular there (alpha and gamma are not defined at the lock):
    interpolating the boundary pose in the coordinates gave cycle displacements off by up to
    2 rad. On the group the pose between samples is exact for a steady rotation.
    """
    w = np.array([0.3, 0.5, 0.2])
    lock = Rotation.from_euler('ZYX', [0.4, np.pi / 2, 0.3])
    start = lock * Rotation.from_rotvec(-w * lock_at)     # at tau = lock_at: the lock
    ws = (w, w, w)
    expected = abg(Rotation.from_rotvec(w * PERIOD))
    path = tmp_path / 'lock'
    synth_bag(path, ['alpha', 'beta', 'gamma'], ws, [list(expected)] * CYCLES, start=start,
              w_approach=w)
    result = analyze_bag(path)
    assert len(result.cycles) == CYCLES
    for cycle in result.cycles[:2]:   # both ends between samples of a steady rotation
        assert np.all(np.isfinite(cycle.measured))
        assert cycle.measured == pytest.approx(expected, abs=1e-8)
    # The last cycle ends where the rotation stops (a jump of the twist between samples).
    assert result.cycles[2].measured == pytest.approx(expected, abs=TOL)
    net = Rotation.from_rotvec(w * PERIOD * CYCLES)
    assert result.measured_net == pytest.approx(abg(net), abs=TOL)


def test_so2_turns_more_than_pi_over_the_cycles(tmp_path: Path) -> None:
    """A planar rotation of 1.4 rad per cycle: 4.2 rad in all, unwrapped."""
    ws = tuple(np.array([0.0, 0.0, 0.7]) for _ in range(CYCLES))
    path = tmp_path / 'so2'
    synth_bag(path, ['theta'], ws, [[0.7 * PERIOD]] * CYCLES,
              start=Rotation.from_rotvec([0.0, 0.0, 2.5]), w_approach=np.array([0.0, 0.0, 0.3]))
    result = analyze_bag(path)
    assert [c.measured for c in result.cycles] == [pytest.approx([1.4], abs=TOL)] * CYCLES
    assert result.predicted_net == pytest.approx([4.2])
    assert result.measured_net == pytest.approx([4.2], abs=TOL)


def test_an_empty_bag_is_an_error(tmp_path: Path) -> None:
    from gait_experiments.bag import BagError

    path = tmp_path / 'empty'
    with BagWriter(path) as bag:
        bag.add_topic('/odom', 'nav_msgs/msg/Odometry')
    with pytest.raises(BagError, match='holds no messages: nothing to analyse'):
        analyze_bag(path)
