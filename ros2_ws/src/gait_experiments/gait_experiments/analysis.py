"""
Predicted versus measured: the analysis of a recorded gait experiment (no rclpy).

From a bag of the suite's topics this computes, per gait cycle, the net fiber displacement the
planner predicted (``GaitPrediction.cycle_displacements``, each cycle of the executed
trajectory with its accumulated momentum, or else ``net_displacement_per_cycle``, the first
cycle from rest; dissertation eqs 6.1-6.5, from a ``/gait_planner/prediction`` topic or,
failing that, the YAML of the bag's custom_data ``gait_suite/prediction``, see
:func:`gait_experiments.bag.update_custom_data`) and the one measured by odometry, ``g_k^{-1}
g_{k+1}`` in the fiber group (the displacement from the cycle's start pose, expressed in the
body frame at that pose: the thesis' "starting at the identity", Section 6.1). The group is
the one whose coordinates the prediction names (SE(2) ``x, y, theta``, SO(2) ``theta``, SO(3)
``alpha, beta, gamma``); every fiber goes through the same code: the odometry pose and twist
are read as the mock bridge publishes them (:func:`gait_mechanics.poses.from_pose_fields`,
:func:`~gait_mechanics.poses.body_velocity_from_twist`), the pose between two samples is
interpolated on the group (:func:`~gait_mechanics.poses.interpolate_pose`, never in Euler
angles, whose rates are singular at beta = +-pi/2) and displacements are group products
(:mod:`gait_mechanics.poses` on :mod:`gait_mechanics.lie`); per joint, the tracking
error between commanded (``/joint_commands``) and measured (``/joint_states``) positions; and
the executor's timing statistics. Figures are drawn by :mod:`gait_experiments.analysis_figures`
(matplotlib imported only there, lazily).

Cycle boundaries, in execution time: a stamped trajectory starts at its header stamp, so
trajectory time ``tau`` is bag time minus the stamp; otherwise the execution maps ``tau`` to
bag time through the executor's ``progress`` (``tau = progress * T``, ``T`` the trajectory
duration);
the trajectory starts with an approach of ``T - cycles * period`` seconds (the planner's
``PlanGait`` trajectory: approach, then the cycles), so cycle ``k`` spans
``tau in [approach + k*period, approach + (k+1)*period]``. ``cycles`` and ``period`` come from
the arguments, else from the YAML of the bag's custom_data ``gait_suite/gait_request``, else
from the recorded GaitPrediction (which also gives the approach duration);
without them the execution is analysed as one cycle (a warning says so), and without a
period it is split into equal cycles with no approach. The net over the cycles compares the
per-cycle prediction composed ``cycles`` times in the fiber group with the odometry from the
first cycle's start to the last one's end; the prediction's ``net_displacement`` (from the
trajectory start, approach included) is compared with the odometry over the whole execution.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
import math
from pathlib import Path
from typing import Any

from gait_mechanics.lie import GROUPS, LieGroup, SE2
from gait_mechanics.poses import (
    body_velocity_from_twist, compose_all, from_pose_fields, interpolate_pose, relative,
    relative_path)
import numpy as np
import yaml

from .bag.errors import BagError
from .bag.reader import BagReader

__all__ = [
    'AnalysisResult',
    'CycleResult',
    'JointTracking',
    'Series',
    'analyze_bag',
    'compose_all',
    'fiber_group',
    'load_series',
    'relative_motion',
    'se2_relative',
]

T_COMMANDS, T_STATES, T_ODOM = '/joint_commands', '/joint_states', '/odom'
T_PREDICTION, T_PATH = '/gait_planner/prediction', '/gait_planner/predicted_path'
T_TRAJECTORY, T_EXECUTOR = '/gait_planner/joint_trajectory', '/gait_executor/state'
MODE_RUNNING = 1


def se2_relative(a: Sequence[float], b: Sequence[float]) -> np.ndarray:
    """
    Return ``a^{-1} b`` for SE(2) poses ``(x, y, theta)``: ``b`` seen from the frame of ``a``.

    :returns: ``(dx, dy, dtheta)`` with ``dx, dy`` in ``a``'s body frame and ``dtheta``
        unwrapped (``b[2] - a[2]``); :func:`gait_mechanics.poses.relative`.
    """
    return relative(SE2, a, b)


@dataclass
class Series:
    """The time series an analysis needs, read from a bag (times in s from the bag start)."""

    start_ns: int = 0
    message_count: int = 0
    joint_names: list[str] = field(default_factory=list)
    cmd_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    cmd_q: dict[str, np.ndarray] = field(default_factory=dict)
    meas_t: dict[str, np.ndarray] = field(default_factory=dict)
    meas_q: dict[str, np.ndarray] = field(default_factory=dict)
    #: Odometry: times and the planar picture of the poses (x, y, unwrapped yaw), (n, 3).
    odom_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    odom: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    #: Odometry orientation quaternions (x, y, z, w), shape (n, 4), and the twist in the body
    #: frame, linear and angular, shape (n, 3) each: with the position, the fiber pose and
    #: body velocity of every fiber (:func:`gait_mechanics.poses.from_pose_fields`).
    odom_quat: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    odom_linear: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    odom_angular: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    #: Predicted path poses (x, y, yaw), shape (m, 3), in the planner's odom frame.
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    prediction: Any = None
    trajectory_duration: float | None = None
    #: Bag time (s) at which the recorded trajectory starts (its header stamp), if stamped.
    trajectory_start: float | None = None
    exec_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    exec_progress: np.ndarray = field(default_factory=lambda: np.zeros(0))
    exec_mode: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    executor_last: Any = None
    custom_data: dict[str, str] = field(default_factory=dict)


def load_series(path: Path | str) -> Series:
    """
    Read the suite's topics from the bag at ``path`` (missing topics stay empty).

    :raises BagError: When the bag cannot be read.
    """
    out = Series()
    with BagReader(path) as bag:
        out.start_ns = bag.start_time if bag.message_count else 0
        out.message_count = bag.message_count
        out.custom_data = bag.custom_data
        present = [t for t in (T_COMMANDS, T_STATES, T_ODOM, T_PREDICTION, T_PATH,
                               T_TRAJECTORY, T_EXECUTOR) if t in bag.topics()]
        cmd_t: list[float] = []
        cmd: dict[str, list[float]] = {}
        meas: dict[str, tuple[list[float], list[float]]] = {}
        odom_t: list[float] = []
        odom_xy: list[tuple[float, float]] = []
        odom_quat: list[tuple[float, float, float, float]] = []
        odom_linear: list[tuple[float, float, float]] = []
        odom_angular: list[tuple[float, float, float]] = []
        exec_rows: list[tuple[float, float, int]] = []
        executor_duration: float | None = None
        for message in bag.messages(present):
            t = (message.timestamp - out.start_ns) * 1e-9
            msg = bag.deserialize(message)
            if message.topic == T_COMMANDS:
                if not out.joint_names:
                    out.joint_names = list(msg.name)
                cmd_t.append(t)
                for name, q in zip(msg.name, msg.position, strict=False):
                    cmd.setdefault(name, []).append(float(q))
            elif message.topic == T_STATES:
                for name, q in zip(msg.name, msg.position, strict=False):
                    ts, qs = meas.setdefault(name, ([], []))
                    ts.append(t)
                    qs.append(float(q))
            elif message.topic == T_ODOM:
                pose = msg.pose.pose
                # The odometry's own stamp is when the pose held (bag time is when it arrived).
                stamp = msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec
                odom_t.append((stamp - out.start_ns) * 1e-9 if stamp else t)
                odom_xy.append((pose.position.x, pose.position.y))
                odom_quat.append(_xyzw(pose.orientation))
                # nav_msgs/Odometry: the twist is in the child (body) frame.
                tw = msg.twist.twist
                odom_linear.append((tw.linear.x, tw.linear.y, tw.linear.z))
                odom_angular.append((tw.angular.x, tw.angular.y, tw.angular.z))
            elif message.topic == T_PREDICTION:
                out.prediction = msg
            elif message.topic == T_PATH:
                out.path = np.array([(p.pose.position.x, p.pose.position.y,
                                      *_xyzw(p.pose.orientation)) for p in msg.poses]
                                    ).reshape(-1, 6)
                out.path = from_pose_fields(SE2, out.path[:, 0], out.path[:, 1],
                                            out.path[:, 2:]).reshape(-1, 3)
                if len(out.path):
                    out.path[:, 2] = np.unwrap(out.path[:, 2])
            elif message.topic == T_TRAJECTORY:
                if len(msg.points):
                    last = msg.points[-1].time_from_start
                    out.trajectory_duration = last.sec + last.nanosec * 1e-9
                    stamp = msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec
                    out.trajectory_start = (stamp - out.start_ns) * 1e-9 if stamp else None
            elif message.topic == T_EXECUTOR:
                exec_rows.append((t, float(msg.progress), int(msg.mode)))
                out.executor_last = msg
                if int(msg.mode) == MODE_RUNNING and float(getattr(msg, 'duration', 0.0)) > 0:
                    executor_duration = float(msg.duration)
    if out.trajectory_duration is None:
        out.trajectory_duration = executor_duration  # ExecutorState.duration, if published
    out.cmd_t = np.array(cmd_t)
    out.cmd_q = {k: np.array(v) for k, v in cmd.items() if len(v) == len(cmd_t)}
    out.meas_t = {k: np.array(v[0]) for k, v in meas.items()}
    out.meas_q = {k: np.array(v[1]) for k, v in meas.items()}
    out.odom_t = np.array(odom_t)
    out.odom_quat = np.array(odom_quat, dtype=float).reshape(-1, 4)
    out.odom_linear = np.array(odom_linear, dtype=float).reshape(-1, 3)
    out.odom_angular = np.array(odom_angular, dtype=float).reshape(-1, 3)
    xy = np.array(odom_xy, dtype=float).reshape(-1, 2)
    out.odom = from_pose_fields(SE2, xy[:, 0], xy[:, 1], out.odom_quat).reshape(-1, 3)
    if len(out.odom):
        out.odom[:, 2] = np.unwrap(out.odom[:, 2])
    if exec_rows:
        rows = np.array(exec_rows)
        out.exec_t, out.exec_progress = rows[:, 0], rows[:, 1]
        out.exec_mode = rows[:, 2].astype(int)
    return out


@dataclass(frozen=True)
class CycleResult:
    """One gait cycle: bag-time span, predicted and measured net displacement."""

    index: int
    t_start: float
    t_end: float
    predicted: tuple[float, ...]
    measured: tuple[float, ...] | None
    difference: tuple[float, ...] | None


@dataclass(frozen=True)
class JointTracking:
    """Tracking error of one joint: measured minus commanded position."""

    name: str
    rms: float
    max: float
    samples: int


@dataclass(frozen=True)
class AnalysisResult:
    """Everything :func:`analyze_bag` found; :meth:`to_dict` is the JSON summary."""

    bag: str
    duration: float
    fiber_coordinates: tuple[str, ...]
    cycles: tuple[CycleResult, ...]
    #: Net displacement over the cycles (first cycle start to last cycle end): predicted as
    #: the per-cycle prediction composed ``cycles`` times, measured from odometry.
    predicted_net: tuple[float, ...] | None
    measured_net: tuple[float, ...] | None
    net_difference: tuple[float, ...] | None
    #: ``|measured - predicted| / |predicted|`` of the net over the cycles, on the
    #: translation (x, y) components, or all of them without translation; None without both.
    net_relative_error: float | None
    #: Over the whole execution, approach included: the planner's ``net_displacement``
    #: and the odometry from the execution start to its end.
    predicted_execution_net: tuple[float, ...] | None
    measured_execution_net: tuple[float, ...] | None
    execution_difference: tuple[float, ...] | None
    joints: tuple[JointTracking, ...]
    executor: dict[str, float]
    command_intervals: dict[str, float]
    cycle_source: str
    warnings: tuple[str, ...] = ()
    figures: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """Return the machine-readable summary (JSON-serialisable; NaN becomes None)."""
        def clean(value: Any) -> Any:
            if isinstance(value, float) and not math.isfinite(value):
                return None
            if isinstance(value, dict):
                return {k: clean(v) for k, v in value.items()}
            if isinstance(value, list | tuple):
                return [clean(v) for v in value]
            return value
        return clean(asdict(self))


def _context(custom: dict[str, str], key: str) -> dict[str, Any]:
    text = custom.get(key, '')
    try:
        data = yaml.safe_load(text) if text else None
    except yaml.YAMLError:
        return {}
    return data if isinstance(data, dict) else {}


@dataclass(frozen=True)
class _Prediction:
    fiber_coordinates: tuple[str, ...]
    net_displacement_per_cycle: tuple[float, ...]
    net_displacement: tuple[float, ...]
    #: What was planned (0 / empty where the prediction does not say).
    cycles: int = 0
    period: float = 0.0
    approach_duration: float = -1.0
    #: Each cycle's predicted displacement g_k^-1 g_(k+1) (cycles x l), empty if unknown.
    cycle_displacements: tuple[tuple[float, ...], ...] = ()


def _cycle_rows(flat: Sequence[float], cycles: int, width: int) -> tuple[tuple[float, ...], ...]:
    values = [float(v) for v in flat]
    if cycles < 1 or width < 1 or len(values) != cycles * width:
        return ()
    return tuple(tuple(values[k * width:(k + 1) * width]) for k in range(cycles))


def _prediction(series: Series) -> _Prediction | None:
    """Return the prediction: the prediction topic, else custom_data gait_suite/prediction."""
    msg = series.prediction
    if msg is not None:
        coords = tuple(msg.fiber_coordinates)
        cycles = int(getattr(msg, 'cycles', 0) or 0)
        return _Prediction(coords, tuple(float(v) for v in msg.net_displacement_per_cycle),
                           tuple(float(v) for v in msg.net_displacement), cycles,
                           float(getattr(msg, 'period', 0.0) or 0.0),
                           float(getattr(msg, 'approach_duration', -1.0)) if cycles else -1.0,
                           _cycle_rows(getattr(msg, 'cycle_displacements', ()), cycles,
                                       len(coords)))
    data = _context(series.custom_data, 'gait_suite/prediction')
    try:
        per_cycle = tuple(float(v) for v in data['net_displacement_per_cycle'])
        coords = tuple(str(c) for c in data.get('fiber_coordinates') or ('x', 'y', 'theta'))
        net = tuple(float(v) for v in data.get('net_displacement') or ())
        cycles = int(data.get('cycles') or 0)
        rows = _cycle_rows(data.get('cycle_displacements') or (), cycles, len(coords))
        return _Prediction(coords, per_cycle, net, cycles, float(data.get('period') or 0.0),
                           float(data.get('approach_duration', -1.0)), rows)
    except (KeyError, TypeError, ValueError):
        return None


def _relative_error(pred: np.ndarray, meas: np.ndarray, coords: Sequence[str]) -> float | None:
    trans = [i for i, c in enumerate(coords) if c in ('x', 'y')]
    idx = trans if trans and np.linalg.norm(pred[trans]) > 1e-12 else list(range(len(pred)))
    scale = float(np.linalg.norm(pred[idx]))
    if scale <= 1e-12:
        return None
    return float(np.linalg.norm(meas[idx] - pred[idx]) / scale)


def fiber_group(coords: Sequence[str]) -> LieGroup | None:
    """Return the fiber group of :mod:`gait_mechanics.lie` with these coordinates, or None."""
    for group in GROUPS.values():
        if tuple(group.coordinates) == tuple(coords):
            return group
    return None


@dataclass(frozen=True)
class _FiberOdometry:
    """The odometry as fiber poses: times (n,), coordinates (n, dim), body velocities (n, dim)."""

    group: LieGroup
    t: np.ndarray
    poses: np.ndarray
    #: Body velocities from the twist, or None when the odometry has no (finite) twist.
    xi: np.ndarray | None


def _fiber_odometry(series: Series, group: LieGroup) -> _FiberOdometry:
    """Return the odometry of ``series`` as poses and body velocities of ``group``."""
    poses = from_pose_fields(group, series.odom[:, 0], series.odom[:, 1], series.odom_quat)
    poses = np.asarray(poses, dtype=float).reshape(-1, group.dim)
    if group.angle_indices and len(poses):
        idx = list(group.angle_indices)
        poses[:, idx] = np.unwrap(poses[:, idx], axis=0)
    xi: np.ndarray | None = None
    if len(series.odom_linear) == len(poses) == len(series.odom_angular):
        xi = body_velocity_from_twist(group, series.odom_linear, series.odom_angular)
        xi = np.asarray(xi, dtype=float).reshape(-1, group.dim)
        if not np.any(xi):
            xi = None  # no twist recorded: the geodesic between samples
    return _FiberOdometry(group, series.odom_t, poses, xi)


def relative_motion(group: LieGroup, poses: np.ndarray) -> np.ndarray:
    """
    Return ``g_0^{-1} g_k`` for each pose ``g_k`` of a path (coordinates, shape (n, dim)).

    :func:`gait_mechanics.poses.relative_path`: angle coordinates are unwrapped along the
    path, so that a turn of more than pi stays a turn of more than pi.
    """
    return relative_path(group, poses)


def _measured(odometry: _FiberOdometry | None, t0: float, t1: float) -> np.ndarray | None:
    """Return the measured displacement ``g(t0)^{-1} g(t1)`` from the odometry, or None."""
    if odometry is None:
        return None
    ts = odometry.t
    if len(ts) < 2 or t0 < ts[0] - 0.05 or t1 > ts[-1] + 0.05:
        return None
    inside = (ts > t0) & (ts < t1)
    path = np.vstack([_pose_at(odometry, t0), odometry.poses[inside], _pose_at(odometry, t1)])
    return relative_motion(odometry.group, path)[-1]


def _odom_pose(series: Series, t: float) -> np.ndarray:
    """Return the planar odometry pose (x, y, yaw) at time t (see :func:`_pose_at`)."""
    return _pose_at(_fiber_odometry(series, SE2), t)


def _pose_at(odometry: _FiberOdometry, t: float) -> np.ndarray:
    """
    Return the fiber pose at time t from the odometry samples and their body velocities.

    Between two samples the pose follows :func:`gait_mechanics.poses.interpolate_pose` (the
    cubic Hermite curve in the Lie algebra, exact for a constant body velocity), or the
    geodesic at constant speed where the odometry has no finite twist. Samples may be tens of
    milliseconds apart on a loaded machine, and a moving body curves in between. Outside the
    samples, the nearest one.
    """
    ts, poses, xi = odometry.t, odometry.poses, odometry.xi
    k = int(np.clip(np.searchsorted(ts, t) - 1, 0, len(ts) - 2))
    h = float(ts[k + 1] - ts[k])
    x0 = x1 = None
    if xi is not None and np.all(np.isfinite(xi[k])) and np.all(np.isfinite(xi[k + 1])):
        x0, x1 = xi[k], xi[k + 1]
    return interpolate_pose(odometry.group, poses[k], x0, poses[k + 1], x1, h,
                            float(t - ts[k]))


def _window(series: Series) -> tuple[np.ndarray, np.ndarray] | None:
    """Return (bag times, trajectory fraction) samples of the execution, monotonic."""
    if len(series.exec_t):
        running = np.flatnonzero(series.exec_mode == MODE_RUNNING)
        if len(running):
            first = running[0]
            stop = min(running[-1] + 2, len(series.exec_t))  # and the sample that ended it
            t = series.exec_t[first:stop]
            p = np.maximum.accumulate(np.clip(series.exec_progress[first:stop], 0.0, 1.0))
            if len(t) >= 2 and p[-1] > p[0]:
                return t, p
    if len(series.cmd_t) >= 2:
        return series.cmd_t[[0, -1]], np.array([0.0, 1.0])
    return None


def analyze_bag(path: Path | str, *, cycles: int | None = None, period: float | None = None,
                approach: float | None = None) -> AnalysisResult:
    """
    Analyse a recorded gait experiment (see the module docstring for the cycle boundaries).

    :param path: The bag directory.
    :param cycles: Number of gait cycles (default: from the bag).
    :param period: Seconds per cycle (default: from the bag's gait request).
    :param approach: Seconds of approach before the first cycle (default: trajectory
        duration minus ``cycles * period``).
    :raises BagError: When the bag cannot be read or an argument is out of range.
    """
    if cycles is not None and cycles < 1:
        raise BagError(f'cycles must be >= 1, got {cycles!r}.')
    if period is not None and not period > 0:
        raise BagError(f'period must be > 0 s, got {period!r}.')
    series = load_series(path)
    if not series.message_count:
        raise BagError(f'bag {str(path)!r} holds no messages: nothing to analyse (were the '
                       'suite topics published while it recorded?).')
    warnings: list[str] = []
    pred = _prediction(series)
    coords = tuple(pred.fiber_coordinates) if pred is not None and len(
        pred.fiber_coordinates) else ('x', 'y', 'theta')
    group = fiber_group(coords)
    if group is None:
        warnings.append(f'fiber coordinates {coords} are those of no fiber group (SE(2), '
                        'SO(2), SO(3)): no measured or composed displacement')
    odometry = _fiber_odometry(series, group) if group is not None else None
    per_cycle = tuple(pred.net_displacement_per_cycle) if pred is not None else ()
    request = _context(series.custom_data, 'gait_suite/gait_request')
    source = 'arguments'
    if cycles is None and int(request.get('cycles') or 0) >= 1:
        cycles, source = int(request['cycles']), 'gait_request'
    if cycles is None and pred is not None and pred.cycles >= 1:
        cycles, source = pred.cycles, 'prediction'
    if cycles is None:
        cycles, source = 1, 'default'
        warnings.append('number of cycles unknown (give cycles, or store gait_suite/'
                        'gait_request in the bag): analysed as one cycle')
    if period is None and float(request.get('period') or 0.0) > 0:
        period = float(request['period'])
    if period is None and pred is not None and pred.period > 0:
        period = pred.period
    if approach is None and pred is not None and pred.cycles == cycles \
            and pred.approach_duration >= 0:
        approach = pred.approach_duration
    # Each cycle's own prediction where the planner gave it (a system with momentum does
    # not repeat its first cycle), else the first cycle's from rest for every cycle.
    planned = pred.cycle_displacements if pred is not None and len(
        pred.cycle_displacements) == cycles else ()
    total = series.trajectory_duration
    if approach is None:
        approach = max(0.0, total - cycles * period) if total and period else 0.0
    cycle_results: list[CycleResult] = []
    execution: tuple[float, float] | None = None
    window = _window(series)
    if series.trajectory_start is not None and total:
        # The executor starts a stamped trajectory at its stamp (joint_trajectory_controller
        # semantics): execution time is exactly bag time minus the stamp.
        start = series.trajectory_start
        window = (np.array([start, start + total]), np.array([0.0, 1.0]))
    elif window is not None and window[1][0] > 0 and total:
        # The first state sample came after the start: extrapolate to progress 0.
        wt, wp = window
        window = (np.concatenate([[wt[0] - wp[0] * total], wt]), np.concatenate([[0.0], wp]))
    if window is None:
        warnings.append('no execution found (no executor state, no joint commands)')
    else:
        wt, wp = window
        if wp[-1] >= 1.0 - 1e-9:
            execution = (float(wt[0]), float(np.interp(1.0, wp, wt)))
        if total and period:
            fractions = [(approach + k * period) / total for k in range(cycles + 1)]
        else:
            if period is None:
                warnings.append('cycle period unknown: execution split into equal cycles')
            first = approach / total if total and approach else 0.0
            fractions = [first + (1.0 - first) * k / cycles for k in range(cycles + 1)]
        times = [float(np.interp(f, wp, wt)) if f <= wp[-1] + 1e-9 else math.nan
                 for f in fractions]
        for k in range(cycles):
            t0, t1 = times[k], times[k + 1]
            if math.isnan(t1):
                warnings.append(f'cycle {k + 1} not completed in the recording')
                break
            meas = _measured(odometry, t0, t1)
            expected = planned[k] if planned else per_cycle
            cycle_results.append(CycleResult(
                k + 1, t0, t1, expected, _tuple(meas), _diff(meas, expected)))
    if not len(series.odom_t):
        warnings.append('no odometry (/odom) in the bag: measured displacement unavailable')
    predicted_net = None
    if group is not None and per_cycle and len(per_cycle) == len(coords):
        steps = [planned[k] if planned else per_cycle for k in range(cycles)]
        predicted_net = _tuple(compose_all(group, steps))
    measured_net = None
    if cycle_results and cycle_results[-1].index == cycles:
        measured_net = _tuple(_measured(odometry, cycle_results[0].t_start,
                                        cycle_results[-1].t_end))
    rel = None
    if predicted_net is not None and measured_net is not None:
        rel = _relative_error(np.array(predicted_net), np.array(measured_net), coords)
    predicted_exec = tuple(pred.net_displacement) if pred is not None and len(
        pred.net_displacement) else None
    measured_exec = _tuple(_measured(odometry, *execution)) if execution else None
    stamps = [a[-1] for a in (series.cmd_t, series.odom_t, series.exec_t) if len(a)]
    return AnalysisResult(
        bag=str(path), duration=float(max(stamps)) if stamps else 0.0,
        fiber_coordinates=coords, cycles=tuple(cycle_results), predicted_net=predicted_net,
        measured_net=measured_net, net_difference=_diff(measured_net, predicted_net or ()),
        net_relative_error=rel, predicted_execution_net=predicted_exec,
        measured_execution_net=measured_exec,
        execution_difference=_diff(measured_exec, predicted_exec or ()),
        joints=tuple(_tracking(series)), executor=_executor_stats(series),
        command_intervals=_intervals(series.cmd_t), cycle_source=source,
        warnings=tuple(warnings))


def _tuple(values: Any) -> tuple[float, ...] | None:
    return None if values is None else tuple(float(v) for v in values)


def _xyzw(q: Any) -> tuple[float, float, float, float]:
    return float(q.x), float(q.y), float(q.z), float(q.w)


def _diff(measured: Any, predicted: Sequence[float]) -> tuple[float, ...] | None:
    if measured is None or not len(predicted) or len(measured) != len(predicted):
        return None
    return tuple(float(m - p) for m, p in zip(measured, predicted, strict=True))


def _tracking(series: Series) -> list[JointTracking]:
    out = []
    if len(series.cmd_t) < 2:
        return out
    for name in series.joint_names:
        if name not in series.cmd_q or name not in series.meas_t:
            continue
        t, q = series.meas_t[name], series.meas_q[name]
        inside = (t >= series.cmd_t[0]) & (t <= series.cmd_t[-1])
        if not inside.any():
            continue
        err = q[inside] - np.interp(t[inside], series.cmd_t, series.cmd_q[name])
        out.append(JointTracking(name, float(np.sqrt(np.mean(err ** 2))),
                                 float(np.max(np.abs(err))), int(inside.sum())))
    return out


def _executor_stats(series: Series) -> dict[str, float]:
    last = series.executor_last
    if last is None:
        return {}
    return {'rate_hz': float(last.rate_hz), 'ticks': float(last.ticks),
            'misses': float(last.misses), 'lateness_p50': float(last.lateness_p50),
            'lateness_p99': float(last.lateness_p99), 'lateness_max': float(last.lateness_max)}


def _intervals(t: np.ndarray) -> dict[str, float]:
    if len(t) < 3:
        return {}
    dt = np.diff(t)
    return {'count': float(len(t)), 'mean': float(dt.mean()), 'p50': float(np.median(dt)),
            'p99': float(np.percentile(dt, 99)), 'max': float(dt.max()),
            'std': float(dt.std()), 'rate_hz': float(1.0 / dt.mean()) if dt.mean() > 0 else 0.0}
