"""
Joint-space pieces of a plan: the robot's joints, the approach segment and the limit checks.

Pure numpy (no ROS). :class:`JointSpec` is what the planner needs to know of a robot's joints
(the robot configuration's map ``joint = offset + gain * base`` and limits, or the identity for
a bare system). :func:`approach` builds the quintic from the current joint state at rest to the
gait's start state (position, velocity, acceleration) in the shortest duration within the
limits; :func:`departure` is its mirror image, from the gait's end state to rest (a gait cycle
ends moving, and a robot cannot stop in zero time). :func:`shortest_period` gives the shortest
cycle period a gait's path allows: joint velocities scale with 1/period and accelerations with
1/period^2 along a fixed path.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

from gait_common.robot_config import RobotConfig
from gait_mechanics import interpolation
import numpy as np

__all__ = ['Approach', 'Departure', 'JointSpec', 'approach', 'departure', 'quintic',
           'shortest_period']


@dataclass(frozen=True)
class JointSpec:
    """The joints of a plan: names, ``joint = offset + gain * base``, limits (inf = none)."""

    names: tuple[str, ...]
    gain: np.ndarray
    offset: np.ndarray
    position_min: np.ndarray
    position_max: np.ndarray
    max_velocity: np.ndarray
    max_acceleration: np.ndarray

    @classmethod
    def identity(cls, names: Sequence[str]) -> JointSpec:
        """Return joints equal to the base variables, without limits (a bare system)."""
        n = len(names)
        inf = np.full(n, math.inf)
        return cls(tuple(names), np.ones(n), np.zeros(n), -inf, inf.copy(), inf.copy(),
                   inf.copy())

    @classmethod
    def from_robot(cls, config: RobotConfig) -> JointSpec:
        """Return the joints of a gait_bringup RobotConfig."""
        js = config.joints
        return cls(tuple(j.name for j in js), np.array([j.gain for j in js]),
                   np.array([j.offset for j in js]),
                   np.array([j.limits.position_min for j in js]),
                   np.array([j.limits.position_max for j in js]),
                   np.array([j.limits.velocity for j in js]),
                   np.array([j.limits.acceleration for j in js]))

    def to_joints(self, r: np.ndarray) -> np.ndarray:
        """Map base values (m, N) to joint positions (m, N)."""
        return self.offset[:, None] + self.gain[:, None] * r

    def to_base(self, q: np.ndarray) -> np.ndarray:
        """Map joint positions (m, N) to base values (m, N)."""
        return (q - self.offset[:, None]) / self.gain[:, None]


def quintic(q0: np.ndarray, q1: np.ndarray, v1: np.ndarray, a1: np.ndarray, T: float,
            t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Evaluate the quintic from (q0, 0, 0) at t = 0 to (q1, v1, a1) at t = T.

    :func:`gait_mechanics.interpolation.quintic` from rest.

    :returns: positions, velocities, accelerations, each of shape (m, len(t)).
    """
    s = np.asarray(t, float)[None, :]
    q0 = np.asarray(q0, float)[:, None]
    return interpolation.quintic(q0, 0.0, 0.0, np.asarray(q1, float)[:, None],
                                 np.asarray(v1, float)[:, None], np.asarray(a1, float)[:, None],
                                 float(T), s)


@dataclass(frozen=True)
class Approach:
    """The approach segment: its duration and a short description of what bounded it."""

    duration: float
    limited_by: str


def _within(joints: JointSpec, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> str:
    """Return '' when the samples respect every limit, else what they exceed."""
    tol = 1e-9
    for j, name in enumerate(joints.names):
        if np.any(q[j] < joints.position_min[j] - tol) or \
                np.any(q[j] > joints.position_max[j] + tol):
            return f'{name} position'
        if np.max(np.abs(v[j])) > joints.max_velocity[j] * (1 + tol):
            return f'{name} velocity'
        if np.max(np.abs(a[j])) > joints.max_acceleration[j] * (1 + tol):
            return f'{name} acceleration'
    return ''


def approach(joints: JointSpec, q0: np.ndarray, q1: np.ndarray, v1: np.ndarray,
             a1: np.ndarray, *, min_duration: float = 0.5,
             max_duration: float = 120.0) -> Approach | None:
    """
    Return the shortest quintic approach from rest at q0 to (q1, v1, a1) within the limits.

    Durations grow geometrically (5 %) from ``min_duration``; each is checked on a dense
    sampling of the quintic.

    :returns: the approach, or None when no duration up to ``max_duration`` respects the
        limits (for example an overshoot beyond a position limit).
    """
    T = float(min_duration)
    last = ''
    while max_duration >= T:
        t = np.linspace(0.0, T, 241)
        q, v, a = quintic(q0, q1, v1, a1, T, t)
        reason = _within(joints, q, v, a)
        if not reason:
            return Approach(T, last or 'minimum duration')
        last = reason
        T *= 1.05
    return None


@dataclass(frozen=True)
class Departure:
    """The departure segment: rest position, duration and what bounded the duration."""

    stop: np.ndarray
    duration: float
    limited_by: str

    def sample(self, q_end: np.ndarray, v_end: np.ndarray, a_end: np.ndarray,
               t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Evaluate the departure at times t in [0, duration] after the gait's end.

        The time-reversed approach from rest at ``stop`` to (q_end, -v_end, a_end): position
        P(t) = Q(T - t), velocity -Q'(T - t), acceleration Q''(T - t).
        """
        T = self.duration
        q, v, a = quintic(self.stop, q_end, -v_end, a_end, T, T - np.asarray(t, float))
        return q, -v, a


def departure(joints: JointSpec, q_end: np.ndarray, v_end: np.ndarray,
              a_end: np.ndarray, *, min_duration: float = 1.0) -> Departure | None:
    """
    Return the shortest quintic from the gait's end state (q, v, a) to rest within the limits.

    The rest position is the end position carried on by a fraction of the end velocity (as a
    braking joint would), clipped to the position limits; of a few such fractions the one
    with the shortest duration is kept. Like the approach it lasts at least ``min_duration``
    seconds, a gentle stop.

    :returns: the departure, or None when none respects the limits.
    """
    best: Departure | None = None
    for carry in (0.3, 0.5, 0.2, 0.1, 0.0):
        stop = np.clip(q_end + carry * v_end, joints.position_min, joints.position_max)
        found = approach(joints, stop, q_end, -v_end, a_end, min_duration=min_duration)
        if found is not None and (best is None or found.duration < best.duration):
            best = Departure(stop, found.duration, found.limited_by)
    return best


def shortest_period(joints: JointSpec, r_dot_unit: np.ndarray,
                    r_ddot_unit: np.ndarray) -> tuple[float, str]:
    """
    Return the shortest cycle period (s) for which a path respects the rate limits.

    :param joints: the joints and their limits.
    :param r_dot_unit: base velocities sampled along the path at period 2*pi (m, N).
    :param r_ddot_unit: base accelerations at period 2*pi (m, N).
    :returns: (period, 'joint velocity|acceleration' that binds), (0.0, '') when unlimited.
    """
    best, why = 0.0, ''
    for j, name in enumerate(joints.names):
        vmax = float(np.max(np.abs(joints.gain[j] * r_dot_unit[j])))
        amax = float(np.max(np.abs(joints.gain[j] * r_ddot_unit[j])))
        # At period T the rates are (2*pi/T) * vmax and (2*pi/T)^2 * amax.
        for kind, need in (
                ('velocity', 2 * math.pi * vmax / joints.max_velocity[j]),
                ('acceleration', 2 * math.pi * math.sqrt(amax / joints.max_acceleration[j]))):
            if math.isfinite(need) and need > best:
                best = need
                limit = joints.max_velocity[j] if kind == 'velocity' else \
                    joints.max_acceleration[j]
                unit = 'rad/s' if kind == 'velocity' else 'rad/s^2'
                why = f'{name} {kind} limit {limit:g} {unit}'
    return best, why
