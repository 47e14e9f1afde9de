"""
Joint mapping and motion limits: radians <-> pulse widths and encoder counts.

Servos: ``us = center_us + direction * us_per_rad * rad``, clamped to ``[min_us, max_us]``
(the Maestro speaks quarter-microseconds, the SSC-32 microseconds). Motors:
``counts = zero_offset + direction * rad / (2 pi) * counts_per_rev * gear_ratio`` where
``gear_ratio`` is the belt/sprocket ratio (motor revolutions per joint revolution).
:class:`MotionLimiter` enforces position, velocity and acceleration limits on the stream of
joint commands before any byte is written.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

from gait_common.hardware_schema import MotorChannel, ServoChannel

__all__ = [
    'JointLimit', 'MotionLimiter', 'counts_to_rad', 'qpps_to_rad_per_s', 'qus_to_rad',
    'rad_per_s_to_qpps', 'rad_to_counts', 'rad_to_qus', 'rad_to_us', 'us_to_rad',
]

TWO_PI = 2.0 * math.pi


def rad_to_us(ch: ServoChannel, rad: float) -> float:
    """Return the pulse width (us) of joint angle ``rad``, clamped to the servo's range."""
    us = ch.center_us + ch.direction * ch.us_per_rad * float(rad)
    return min(ch.max_us, max(ch.min_us, us))


def us_to_rad(ch: ServoChannel, us: float) -> float:
    """Return the joint angle (rad) of pulse width ``us``."""
    return (float(us) - ch.center_us) / (ch.direction * ch.us_per_rad)


def rad_to_qus(ch: ServoChannel, rad: float) -> int:
    """Return the Maestro target (quarter-microseconds, integer) of joint angle ``rad``."""
    return round(4.0 * rad_to_us(ch, rad))


def qus_to_rad(ch: ServoChannel, qus: int) -> float:
    """Return the joint angle of a Maestro position in quarter-microseconds."""
    return us_to_rad(ch, qus / 4.0)


def _counts_per_rad(m: MotorChannel) -> float:
    return m.direction * m.counts_per_rev * m.gear_ratio / TWO_PI


def rad_to_counts(m: MotorChannel, rad: float) -> int:
    """Return the encoder count (integer) of joint angle ``rad``."""
    return round(m.zero_offset + _counts_per_rad(m) * float(rad))


def counts_to_rad(m: MotorChannel, counts: int) -> float:
    """Return the joint angle of an encoder count."""
    return (counts - m.zero_offset) / _counts_per_rad(m)


def rad_per_s_to_qpps(m: MotorChannel, rate: float) -> int:
    """Return the signed encoder speed (quadrature pulses per second) of a joint rate."""
    return round(_counts_per_rad(m) * float(rate))


def qpps_to_rad_per_s(m: MotorChannel, qpps: float) -> float:
    """Return the joint rate (rad/s) of a signed encoder speed."""
    return float(qpps) / _counts_per_rad(m)


@dataclass(frozen=True)
class JointLimit:
    """Limits of one joint: position range (rad), speed (rad/s), acceleration (rad/s^2)."""

    position_min: float
    position_max: float
    velocity: float
    acceleration: float

    def __post_init__(self) -> None:
        """Validate the limits."""
        if not self.position_min < self.position_max:
            raise ValueError(f'position: min {self.position_min} must be < max '
                             f'{self.position_max}.')
        if not (self.velocity > 0 and self.acceleration > 0):
            raise ValueError(f'velocity, acceleration: must be > 0, got {self.velocity}, '
                             f'{self.acceleration}.')


class MotionLimiter:
    """
    Turn a stream of position targets into one that respects the joints' limits.

    Each call moves every joint from its last output toward its target with a speed that is
    at most the joint's velocity limit, changes by at most ``acceleration * dt`` per call, and
    is at most the speed from which the joint can still stop at the target (plus
    ``|v_target|``) so a joint can stop at a held target without
    overshooting. Positions are clamped to the joint's range first.
    """

    def __init__(self, limits: Sequence[JointLimit]) -> None:
        """Create the limiter; it starts uninitialised (see :meth:`reset`)."""
        self.limits = tuple(limits)
        self.position: list[float] | None = None
        self.velocity = [0.0] * len(self.limits)

    def reset(self, position: Sequence[float]) -> None:
        """Start from ``position`` at rest (e.g. the measured joint positions)."""
        if len(position) != len(self.limits):
            raise ValueError(f'position: expected {len(self.limits)} values, got '
                             f'{len(position)}.')
        self.position = [min(lim.position_max, max(lim.position_min, float(p)))
                         for lim, p in zip(self.limits, position, strict=True)]
        self.velocity = [0.0] * len(self.limits)

    def clamp(self, target: Sequence[float]) -> list[float]:
        """Return ``target`` clamped to every joint's position range."""
        return [min(lim.position_max, max(lim.position_min, float(t)))
                for lim, t in zip(self.limits, target, strict=True)]

    def step(self, target: Sequence[float], dt: float,
             target_velocity: Sequence[float] | None = None) -> list[float]:
        """
        Return the next limited positions toward ``target`` after ``dt`` seconds.

        :param target_velocity: The commanded velocities, if known (lets the limiter keep
            up with a moving target); zeros otherwise.
        """
        goal = self.clamp(target)
        if self.position is None:
            self.reset(goal)
            assert self.position is not None
            return list(self.position)
        if not dt > 0:
            return list(self.position)
        vt = list(target_velocity) if target_velocity is not None else [0.0] * len(goal)
        out: list[float] = []
        for i, lim in enumerate(self.limits):
            p, v = self.position[i], self.velocity[i]
            err = goal[i] - p
            want = err / dt
            # Fastest speed from which steps of a*dt deceleration still stop at the goal:
            # k steps cover a dt^2 k (k + 1) / 2.
            adt = lim.acceleration * dt
            k = (math.sqrt(1.0 + 8.0 * abs(err) / (adt * dt)) - 1.0) / 2.0
            cap = k * adt + abs(float(vt[i]))
            want = max(-cap, min(cap, want))
            want = max(v - lim.acceleration * dt, min(v + lim.acceleration * dt, want))
            want = max(-lim.velocity, min(lim.velocity, want))
            new = p + want * dt
            # Never step past the goal (the cap is a continuous-time bound).
            if (goal[i] - new) * err < 0:
                new = goal[i]
            new = min(lim.position_max, max(lim.position_min, new))
            self.velocity[i] = (new - p) / dt
            self.position[i] = new
            out.append(new)
        return out
