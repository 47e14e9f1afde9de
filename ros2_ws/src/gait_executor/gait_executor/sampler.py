"""
Joint-trajectory sampling, as ros2_controllers' joint_trajectory_controller does it.

A pure class (no ROS): :class:`TrajectorySampler` owns the executor's commanded joint state and
the active trajectory. Like ``joint_trajectory_controller/trajectory.cpp``:

- the trajectory's joint names may come in any order and may be a subset of the executor's
  joints: the joints it does not name hold their commanded position;
- an incoming trajectory passes a row of named checks (:func:`check_trajectory`) that return
  the reason for a rejection (never raising inside the control loop): empty, non-monotonic
  ``time_from_start``, mismatched array sizes, unknown or duplicate joints, non-finite values,
  limits exceeded, or an old stamp (the whole trajectory already in the past);
- stamp 0 means "start now"; a future stamp starts the trajectory then (holding until then);
- the current commanded state (position, velocity, acceleration) is prepended at the moment
  the trajectory takes over, so replacing a running trajectory causes no jump;
- between knots the interpolation is linear (positions only), cubic Hermite (positions and
  velocities) or quintic (positions, velocities and accelerations), by the fields present
  (:mod:`gait_mechanics.interpolation`);
- after the last knot the last position is held with zero velocity.

Times are seconds in one time base chosen by the caller (the executor uses ROS time).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
import math

from gait_mechanics.interpolation import cubic_hermite, quintic
import numpy as np

__all__ = [
    'JointLimit',
    'SampledState',
    'Trajectory',
    'TrajectoryPoint',
    'TrajectorySampler',
    'check_trajectory',
    'interpolate',
]

#: Relative slack of the limit checks (a knot exactly on a limit passes).
LIMIT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class JointLimit:
    """Limits of one joint; ``None`` = unlimited."""

    position_min: float | None = None
    position_max: float | None = None
    velocity: float | None = None
    acceleration: float | None = None


@dataclass(frozen=True)
class TrajectoryPoint:
    """One knot: time from the trajectory start (s) and per-joint values (empty = absent)."""

    time_from_start: float
    positions: tuple[float, ...]
    velocities: tuple[float, ...] = ()
    accelerations: tuple[float, ...] = ()


@dataclass(frozen=True)
class Trajectory:
    """A joint trajectory: ``stamp`` 0 = start on receipt; ``trajectory_id`` labels it."""

    joint_names: tuple[str, ...]
    points: tuple[TrajectoryPoint, ...]
    stamp: float = 0.0
    trajectory_id: str = ''


@dataclass(frozen=True)
class SampledState:
    """The commanded state at one instant, in the sampler's joint order."""

    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    active: bool
    progress: float


def _finite(values: Sequence[float]) -> int:
    """Return the index of the first non-finite value, or -1."""
    for i, v in enumerate(values):
        if not math.isfinite(v):
            return i
    return -1


def check_trajectory(traj: Trajectory, joint_names: Sequence[str],
                     limits: Mapping[str, JointLimit] | None = None,
                     now: float | None = None) -> str:
    """
    Run the named checks on a trajectory; return '' if it passes, else the reason.

    :param traj: the incoming trajectory.
    :param joint_names: the joints the executor commands.
    :param limits: per-joint limits by name (missing = unlimited).
    :param now: the current time (for the old-stamp check); None skips that check.
    :returns: '' or a sentence naming the check, the point index, the joint and the value.
    """
    names = list(traj.joint_names)
    if not traj.points:
        return 'empty trajectory: no points'
    if not names:
        return 'empty trajectory: no joint names'
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        return f'duplicate joint name {dup!r}'
    unknown = [n for n in names if n not in joint_names]
    if unknown:
        return f'unknown joint {unknown[0]!r}; known joints: {", ".join(joint_names)}'
    n = len(names)
    has_vel = bool(traj.points[0].velocities)
    has_acc = bool(traj.points[0].accelerations)
    previous = -math.inf
    for i, p in enumerate(traj.points):
        if not math.isfinite(p.time_from_start):
            return f'point {i}: non-finite time_from_start {p.time_from_start!r}'
        if p.time_from_start < 0.0:
            return f'point {i}: negative time_from_start {p.time_from_start!r}'
        if not p.time_from_start > previous:
            return (f'point {i}: time_from_start {p.time_from_start!r} is not after the '
                    f'previous point ({previous!r}): times must increase strictly')
        previous = p.time_from_start
        for field, single, values, present in (
                ('positions', 'position', p.positions, True),
                ('velocities', 'velocity', p.velocities, has_vel),
                ('accelerations', 'acceleration', p.accelerations, has_acc)):
            expected = n if present else 0
            if len(values) != expected:
                return (f'point {i}: {field} has {len(values)} values, expected {expected} '
                        f'(one per joint name, the same fields on every point)')
            bad = _finite(values)
            if bad >= 0:
                return f'point {i} joint {names[bad]!r}: non-finite {single} {values[bad]!r}'
        if limits:
            reason = _check_limits(i, p, names, limits)
            if reason:
                return reason
    if now is not None and traj.stamp > 0.0 and traj.stamp + previous < now:
        return (f'old trajectory: it ended at {traj.stamp + previous:.6f} s, before now '
                f'({now:.6f} s)')
    return ''


def _exceeds(value: float, bound: float) -> bool:
    return abs(value) > bound * (1.0 + LIMIT_TOLERANCE) + LIMIT_TOLERANCE


def _check_limits(i: int, p: TrajectoryPoint, names: Sequence[str],
                  limits: Mapping[str, JointLimit]) -> str:
    for j, name in enumerate(names):
        lim = limits.get(name)
        if lim is None:
            continue
        q = p.positions[j]
        slack = LIMIT_TOLERANCE * (1.0 + abs(q))
        low = lim.position_min is not None and q < lim.position_min - slack
        high = lim.position_max is not None and q > lim.position_max + slack
        if low or high:
            return (f'point {i} joint {name!r}: position {q!r} outside the limits '
                    f'[{lim.position_min}, {lim.position_max}]')
        if p.velocities and lim.velocity is not None and _exceeds(p.velocities[j], lim.velocity):
            return (f'point {i} joint {name!r}: velocity {p.velocities[j]!r} exceeds the '
                    f'limit {lim.velocity}')
        if p.accelerations and lim.acceleration is not None and \
                _exceeds(p.accelerations[j], lim.acceleration):
            return (f'point {i} joint {name!r}: acceleration {p.accelerations[j]!r} exceeds '
                    f'the limit {lim.acceleration}')
    return ''


def interpolate(degree: int, duration: float, start: tuple[np.ndarray, ...],
                end: tuple[np.ndarray, ...], s: float) -> tuple[np.ndarray, ...]:
    """
    Interpolate one segment at time ``s`` in [0, duration] from its end states.

    :param degree: 1 (linear in positions), 3 (cubic Hermite) or 5 (quintic).
    :param duration: segment length T > 0 (s).
    :param start: (position, velocity, acceleration) arrays at s = 0.
    :param end: the same at s = T.
    :returns: (position, velocity, acceleration) at s.
    """
    p0, v0, a0 = start
    p1, v1, a1 = end
    T = duration
    s = min(max(s, 0.0), T)
    if degree == 1:
        v = (p1 - p0) / T
        return p0 + v * s, v, np.zeros_like(p0)
    if degree == 3:
        return cubic_hermite(p0, v0, p1, v1, T, s)
    return quintic(p0, v0, a0, p1, v1, a1, T, s)


class _Active:
    """An accepted trajectory mapped onto the sampler's joints, with its start state."""

    def __init__(self, traj: Trajectory, index: list[int], start_time: float,
                 start_offset: float, start_state: tuple[np.ndarray, ...], n: int) -> None:
        self.traj = traj
        self.start_time = start_time
        first = traj.points[0]
        self.degree = 5 if first.accelerations else 3 if first.velocities else 1
        hold_p, hold_v, hold_a = (a.copy() for a in start_state)
        times = [p.time_from_start for p in traj.points]
        knots_p, knots_v, knots_a = [], [], []
        for p in traj.points:
            kp = hold_p.copy()
            kv = np.zeros(n)
            ka = np.zeros(n)
            kp[index] = p.positions
            if p.velocities:
                kv[index] = p.velocities
            if p.accelerations:
                ka[index] = p.accelerations
            knots_p.append(kp)
            knots_v.append(kv)
            knots_a.append(ka)
        # Joints the trajectory does not name hold their commanded position, velocity 0.
        others = [j for j in range(n) if j not in index]
        hold_v[others] = 0.0
        hold_a[others] = 0.0
        if times[0] > start_offset:
            # Prepend the current commanded state where the trajectory takes over.
            times.insert(0, start_offset)
            knots_p.insert(0, hold_p)
            knots_v.insert(0, hold_v)
            knots_a.insert(0, hold_a)
        self.hold = hold_p
        self.times = np.asarray(times)
        self.p = knots_p
        self.v = knots_v
        self.a = knots_a
        self.duration = float(traj.points[-1].time_from_start)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        """Return (p, v, a, still_running) at trajectory time t (s from start)."""
        times = self.times
        if t < 0.0:  # a future stamp: hold the commanded state until the start
            return self.hold.copy(), np.zeros_like(self.hold), np.zeros_like(self.hold), True
        if t <= times[0]:
            return self.p[0].copy(), self.v[0].copy(), self.a[0].copy(), True
        if t >= times[-1]:
            last = self.p[-1].copy()
            return last, np.zeros_like(last), np.zeros_like(last), False
        k = int(np.searchsorted(times, t, side='right')) - 1
        seg = float(times[k + 1] - times[k])
        p, v, a = interpolate(self.degree, seg, (self.p[k], self.v[k], self.a[k]),
                              (self.p[k + 1], self.v[k + 1], self.a[k + 1]),
                              t - float(times[k]))
        return p, v, a, True


class TrajectorySampler:
    """
    The executor's commanded state and active trajectory (see the module docstring).

    :param joint_names: the joints commanded, in output order.
    :param limits: per-joint limits by name (missing = unlimited).
    :param initial_positions: the commanded positions before any trajectory (default 0).
    """

    def __init__(self, joint_names: Sequence[str],
                 limits: Mapping[str, JointLimit] | None = None,
                 initial_positions: Sequence[float] | None = None) -> None:
        self.joint_names = tuple(joint_names)
        self.limits = dict(limits or {})
        n = len(self.joint_names)
        p0 = np.zeros(n) if initial_positions is None else np.asarray(initial_positions, float)
        self._p = p0.copy()
        self._v = np.zeros(n)
        self._a = np.zeros(n)
        self._active: _Active | None = None
        self._paused_at: float | None = None
        self.trajectory_id = ''
        self.last_progress = 0.0

    # --- state ----------------------------------------------------------------------
    @property
    def running(self) -> bool:
        """Return True while a trajectory is active (paused or not)."""
        return self._active is not None

    @property
    def paused(self) -> bool:
        """Return True while paused."""
        return self._paused_at is not None

    @property
    def target(self) -> np.ndarray | None:
        """Return the positions (every joint) the running trajectory ends at, or None."""
        return None if self._active is None else self._active.p[-1].copy()

    def reset(self, positions: Sequence[float]) -> None:
        """Set the commanded state to ``positions`` at rest (no trajectory)."""
        self._p = np.asarray(positions, dtype=float).copy()
        self._v[:] = 0.0
        self._a[:] = 0.0
        self._active = None
        self._paused_at = None

    def current(self) -> SampledState:
        """Return the last commanded state."""
        return SampledState(self._p.copy(), self._v.copy(), self._a.copy(), self.running,
                            self.last_progress)

    # --- commands -------------------------------------------------------------------
    def set_trajectory(self, traj: Trajectory, now: float) -> str:
        """
        Accept a trajectory, replacing the running one from the current commanded state.

        :param traj: the trajectory (stamp 0 = start now).
        :param now: the current time.
        :returns: '' when accepted, else the rejection reason (the running one goes on).
        """
        reason = check_trajectory(traj, self.joint_names, self.limits, now)
        if reason:
            return reason
        self.sample(now)  # bring the commanded state to now
        start = now if traj.stamp <= 0.0 else traj.stamp
        index = [self.joint_names.index(n) for n in traj.joint_names]
        offset = max(0.0, now - start)
        self._active = _Active(traj, index, start, offset, (self._p, self._v, self._a),
                               len(self.joint_names))
        self._paused_at = None
        self.trajectory_id = traj.trajectory_id
        self.last_progress = 0.0
        return ''

    def hold(self, now: float) -> None:
        """Stop: drop the trajectory and hold the current commanded position at rest."""
        self.sample(now)
        self._active = None
        self._paused_at = None
        self._v[:] = 0.0
        self._a[:] = 0.0

    def pause(self, now: float) -> bool:
        """Freeze the trajectory's time at ``now`` (hold position); False if nothing runs."""
        if self._active is None or self._paused_at is not None:
            return False
        self.sample(now)
        self._paused_at = now
        self._v[:] = 0.0
        self._a[:] = 0.0
        return True

    def resume(self, now: float) -> bool:
        """Continue a paused trajectory where it was paused; False if not paused."""
        if self._active is None or self._paused_at is None:
            return False
        self._active.start_time += now - self._paused_at
        self._paused_at = None
        return True

    # --- the loop's call ------------------------------------------------------------
    def sample(self, now: float) -> SampledState:
        """Advance the commanded state to ``now`` and return it (never raises)."""
        active = self._active
        if active is not None and self._paused_at is None:
            t = now - active.start_time
            p, v, a, running = active.state(t)
            self._p, self._v, self._a = p, v, a
            if active.duration > 0.0:
                self.last_progress = min(1.0, max(0.0, t / active.duration))
            if not running and t >= active.duration:
                self.last_progress = 1.0
                self._active = None
        return self.current()
