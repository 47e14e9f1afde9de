"""
The joint trajectory of a plan: the request's numbers, the period, the checks and the knots.

No ROS and no caches. The steps of :meth:`gait_planner.planner.Planner.plan` between the gait
choice and the prediction: :func:`request_numbers` validates the period, amplitude and cycles;
:func:`choose_period` gives the period the joints' rate limits allow; :func:`check_gait_path`
checks the cycle against the position limits and the singular set; :func:`build_trajectory`
joins the approach from the current joints, the cycles and the departure to rest into knots
(:class:`Trajectory`), each segment checked.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from gait_mechanics.gaits import Gait
from gait_mechanics.gaits.base import MAX_PERIOD, MIN_PERIOD
from gait_mechanics.model import CompiledModel
import numpy as np

from gait_planner.planning_approach import (approach, Approach, departure, Departure,
                                            JointSpec, quintic, shortest_period)
from gait_planner.planning_records import PlanError, PlanRequest, Target, UnitGrid

__all__ = ['MAX_AMPLITUDE_SCALE', 'MAX_KNOTS', 'RequestNumbers', 'TimedGait', 'Trajectory',
           'build_trajectory', 'check_gait_path', 'check_singular_path', 'choose_period',
           'request_numbers']

#: Bounds of a request: amplitude scale, knots of one trajectory. The period's are the gaits'
#: (MIN_PERIOD, MAX_PERIOD); a system without a robot file has no velocity limit to bound it.
MAX_AMPLITUDE_SCALE = 10.0
MAX_KNOTS = 200_000


class TimedGait:
    """A unit-period gait (period 2*pi) run at another period, by exact time scaling."""

    def __init__(self, unit: Gait, period: float) -> None:
        self.unit = unit
        self.period = float(period)
        self.omega = 2 * math.pi / self.period
        self.name = unit.name

    def r(self, t: np.ndarray) -> np.ndarray:
        """Return the base values at times t (s), shape (m, len(t))."""
        return self.unit.r(self.omega * np.asarray(t, float))

    def r_dot(self, t: np.ndarray) -> np.ndarray:
        """Return the base velocities at times t."""
        return self.omega * self.unit.r_dot(self.omega * np.asarray(t, float))

    def r_ddot(self, t: np.ndarray) -> np.ndarray:
        """Return the base accelerations at times t."""
        return self.omega ** 2 * self.unit.r_ddot(self.omega * np.asarray(t, float))


@dataclass(frozen=True)
class RequestNumbers:
    """A request's validated numbers: ``period`` 0 means the target's default."""

    period: float
    scale: float
    cycles: int


def _number(value: float, name: str) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise PlanError(f'{name}: must be finite, got {value!r}.')
    return value


def request_numbers(request: PlanRequest, target: Target) -> RequestNumbers:
    """
    Return the period, amplitude scale (0 = 1.0) and cycles of a request, validated.

    :raises PlanError: On a number out of its range (the message gives the range).
    """
    period = _number(request.period, 'period')
    scale = _number(request.amplitude_scale, 'amplitude_scale') or 1.0
    if not (period == 0.0 or MIN_PERIOD <= period <= MAX_PERIOD):
        raise PlanError(f'period: must be in [{MIN_PERIOD:g}, {MAX_PERIOD:g}] seconds (0 = the '
                        f'default), got {period!r}.')
    if not 0.0 < scale <= MAX_AMPLITUDE_SCALE:
        raise PlanError(f'amplitude_scale: must be in (0, {MAX_AMPLITUDE_SCALE:g}] (0 = 1.0), '
                        f'got {scale!r}.')
    cycles = int(request.cycles)
    if not 1 <= cycles <= target.max_cycles:
        raise PlanError(f'cycles: must be between 1 and {target.max_cycles}, got {cycles}.')
    return RequestNumbers(period, scale, cycles)


def choose_period(joints: JointSpec, grid: UnitGrid, gait_name: str, requested: float,
                  default: float, notes: list[str]) -> float:
    """
    Return the cycle period: the requested one, or the default stretched to the rate limits.

    Along a fixed path joint velocities scale with 1/period and accelerations with 1/period^2
    (:func:`shortest_period`); a stretched default is noted in ``notes``.

    :raises PlanError: When the requested period is too short, or no allowed period is long
        enough.
    """
    t_min, binding = shortest_period(joints, grid.r_dot, grid.r_ddot)
    if t_min > MAX_PERIOD:
        # No allowed period respects the rate limits: stretching the period beyond the gaits'
        # bound would check the path at absurd times (t = 1e27 s for a gait with a pole).
        raise PlanError(f'the gait {gait_name!r} needs a period of at least '
                        f'{t_min:.4g} s for the {binding}, more than the longest allowed '
                        f'({MAX_PERIOD:g} s); scale it down (amplitude_scale) or smooth it.')
    if requested == 0.0:
        period = default
        if period < t_min:
            period = math.ceil(t_min * 1.001 * 100.0) / 100.0
            notes.append(f'default period {default:g} s stretched to {period:g} s for the '
                         f'{binding}')
        return period
    if requested < t_min * (1.0 - 1e-9):
        raise PlanError(
            f'period: {requested:g} s is too short for the {binding}: the shortest feasible '
            f'period is {math.ceil(t_min * 1000.0) / 1000.0:.3f} s.')
    return requested


def _check_positions(joints: JointSpec, t: np.ndarray, q: np.ndarray, what: str) -> None:
    for j, name in enumerate(joints.names):
        for bound, bad in ((joints.position_min[j], q[j] < joints.position_min[j] - 1e-9),
                           (joints.position_max[j], q[j] > joints.position_max[j] + 1e-9)):
            if np.any(bad):
                i = int(np.flatnonzero(bad)[0])
                raise PlanError(
                    f'{what} leaves the position limits of joint {name!r}: {q[j, i]:.4f} rad '
                    f'at t = {t[i]:.3f} s, limits [{joints.position_min[j]:g}, '
                    f'{joints.position_max[j]:g}] (bound {bound:g}); scale the gait down '
                    '(amplitude_scale) or change the robot file.')


def check_singular_path(model: CompiledModel, t: np.ndarray, r: np.ndarray, what: str) -> float:
    """
    Return the smallest |singular value| along a sampled base path.

    :raises PlanError: When the path meets the singular set (a sample on it, or a sign change
        of the singular value between samples, located by linear interpolation).
    """
    sv = np.asarray(model.singular_value(r), float)
    if sv.ndim == 0:
        sv = np.full(t.shape, float(sv))
    sing = np.asarray(model.is_singular(r), bool) | ~np.isfinite(sv)
    cross = np.flatnonzero(np.sign(sv[:-1]) * np.sign(sv[1:]) < 0)
    hits = np.flatnonzero(sing)
    if hits.size or cross.size:
        if hits.size and (not cross.size or hits[0] <= cross[0]):
            i = int(hits[0])
            t_hit, r_hit = float(t[i]), r[:, i]
        else:  # linear interpolation of the sign change of the singular value
            i = int(cross[0])
            w = float(sv[i] / (sv[i] - sv[i + 1]))
            t_hit = float(t[i] + w * (t[i + 1] - t[i]))
            r_hit = r[:, i] + w * (r[:, i + 1] - r[:, i])
        raise PlanError(f'{what} crosses the singular set of {model.system_id} at '
                        f't = {t_hit:.4f} s, r = {np.round(r_hit, 4).tolist()}.')
    return float(np.min(np.abs(sv)))


def check_gait_path(model: CompiledModel, joints: JointSpec, grid: UnitGrid, period: float,
                    gait_name: str) -> float:
    """
    Check one cycle at ``period`` on its check grid; return its distance to the singular set.

    :raises PlanError: When the path is not finite, leaves the position limits or crosses the
        singular set.
    """
    t_check = grid.s * (period / (2 * math.pi))
    what = f'the gait {gait_name!r}'
    if not np.all(np.isfinite(grid.r)):  # grid.r = the timed gait's r(t_check): same phases
        raise PlanError(f'{what} is not finite along its path.')
    _check_positions(joints, t_check, joints.to_joints(grid.r), what)
    return check_singular_path(model, t_check, grid.r, what)


@dataclass(frozen=True)
class Trajectory:
    """
    The knots of a plan and the segments they sample: approach, gait cycles, departure.

    ``times`` (N + 1,) starts at 0; ``q``, ``v``, ``a`` are (J, N + 1) in joint units. The
    approach runs from rest at ``q0`` to the gait's start state ``start`` (position, velocity,
    acceleration) in ``approach.duration`` s; the departure from the end state ``end`` to rest.
    ``measured_q0`` is the measured start (None: the approach starts at the gait's start).
    """

    gait: TimedGait
    cycles: int
    q0: np.ndarray
    measured_q0: np.ndarray | None
    start: tuple[np.ndarray, np.ndarray, np.ndarray]
    approach: Approach
    end: tuple[np.ndarray, np.ndarray, np.ndarray]
    departure: Departure
    times: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    min_singular_distance: float

    @property
    def gait_duration(self) -> float:
        """Return the seconds of the gait cycles."""
        return self.cycles * self.gait.period

    def approach_at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the approach's positions, velocities, accelerations at t in [0, duration]."""
        return quintic(self.q0, *self.start, self.approach.duration, t)

    def departure_at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the departure's positions, velocities, accelerations at t in [0, duration]."""
        return self.departure.sample(*self.end, t)


def _state_at(joints: JointSpec, gait: TimedGait,
              t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the joint position, velocity and acceleration of the gait at time t."""
    at = np.array([t])
    return (joints.to_joints(gait.r(at))[:, 0], joints.gain * gait.r_dot(at)[:, 0],
            joints.gain * gait.r_ddot(at)[:, 0])


def _approach_start(joints: JointSpec, q1: np.ndarray, current_joints: dict[str, float] | None,
                    notes: list[str]) -> tuple[np.ndarray, np.ndarray | None]:
    """Return where the approach starts and the measured joints (None when unknown)."""
    known = current_joints or {}
    if all(n in known for n in joints.names):
        q0 = np.array([float(known[n]) for n in joints.names])
        if not np.all(np.isfinite(q0)):
            raise PlanError('the current joint state is not finite.')
        return q0, q0
    notes.append('no joint state known: the approach starts at the gait start')
    return q1.copy(), None


def _segments(joints: JointSpec, q0: np.ndarray, start: tuple[np.ndarray, ...],
              end: tuple[np.ndarray, ...]) -> tuple[Approach, Departure]:
    """Return the approach from rest at q0 to the gait's start state, and the departure."""
    app = approach(joints, q0, *start, min_duration=1.0)
    if app is None:
        raise PlanError('cannot reach the gait start from the current joints '
                        f'{np.round(q0, 4).tolist()} within the joint limits.')
    # Departure from the gait's end state to rest: a cycle ends moving, and stopping in zero
    # time would ask the joints for unbounded acceleration.
    dep = departure(joints, *end)
    if dep is None:
        raise PlanError('cannot bring the joints to rest after the gait within the joint '
                        'limits.')
    return app, dep


def build_trajectory(model: CompiledModel, joints: JointSpec, gait: TimedGait, cycles: int,
                     spacing: float, current_joints: dict[str, float] | None,
                     gait_distance: float, notes: list[str]) -> Trajectory:
    """
    Return the knots: approach from the current joints (at rest), the cycles, departure.

    Knots lie ``spacing`` s apart or closer; the approach and departure are checked against
    the position limits and the singular set (the cycles were, by :func:`check_gait_path`,
    whose distance ``gait_distance`` enters the trajectory's).

    :raises PlanError: When a segment is infeasible or the trajectory has too many knots.
    """
    Tg = cycles * gait.period
    start, end = _state_at(joints, gait, 0.0), _state_at(joints, gait, Tg)
    q0, measured_q0 = _approach_start(joints, start[0], current_joints, notes)
    app, dep = _segments(joints, q0, start, end)
    Ta, Td = app.duration, dep.duration
    if (Ta + Tg + Td) / spacing > MAX_KNOTS:
        raise PlanError(f'the trajectory would have more than {MAX_KNOTS} knots '
                        f'({cycles} x {gait.period:g} s at {spacing:g} s spacing); ask for '
                        'fewer cycles or a shorter period.')
    t_a = np.linspace(0.0, Ta, max(2, math.ceil(Ta / spacing)) + 1)
    t_g = np.linspace(0.0, Tg, cycles * max(8, math.ceil(gait.period / spacing)) + 1)
    t_d = np.linspace(0.0, Td, max(2, math.ceil(Td / spacing)) + 1)
    qa, va, aa = quintic(q0, *start, Ta, t_a)
    _check_positions(joints, t_a, qa, 'the approach')
    qg = joints.to_joints(gait.r(t_g))
    vg = joints.gain[:, None] * gait.r_dot(t_g)
    ag = joints.gain[:, None] * gait.r_ddot(t_g)
    qd, vd, ad = dep.sample(*end, t_d)
    _check_positions(joints, t_d, qd, 'the departure')
    distance = min(check_singular_path(model, t_a, joints.to_base(qa), 'the approach'),
                   gait_distance,
                   check_singular_path(model, t_d, joints.to_base(qd), 'the departure'))
    return Trajectory(
        gait=gait, cycles=cycles, q0=q0, measured_q0=measured_q0, start=start, approach=app,
        end=end, departure=dep, times=np.concatenate([t_a, Ta + t_g[1:], Ta + Tg + t_d[1:]]),
        q=np.concatenate([qa, qg[:, 1:], qd[:, 1:]], axis=1),
        v=np.concatenate([va, vg[:, 1:], vd[:, 1:]], axis=1),
        a=np.concatenate([aa, ag[:, 1:], ad[:, 1:]], axis=1), min_singular_distance=distance)
