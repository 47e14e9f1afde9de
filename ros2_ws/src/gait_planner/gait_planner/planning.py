"""
Gait planning for a robot or a bare system: the pure logic behind the planner node.

No ROS here (the node in :mod:`gait_planner.planner_node` is a thin adapter): a
:class:`PlanRequest` (the fields of gait_interfaces/PlanGait) plus the current joint state
give a :class:`Plan` (joint trajectory knots with positions, velocities and accelerations,
the approach from the current joints, and the core's prediction of the body motion), or a
:class:`PlanError` whose message says what is wrong and how to fix it.

This module validates the request's numbers and builds the trajectory; the records live in
:mod:`gait_planner.planning_records`, target resolution and gait choice in
:mod:`gait_planner.planning_select` (all re-exported here).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gait_planner.planning_approach import (
    approach, departure, JointSpec, quintic, shortest_period)
from gait_planner.planning_records import (elide, GaitListing, GaitSummary, MeasuredMotion,
                                           MESSAGE_LIMIT, Plan, PlanError, PlannerOverrides,
                                           PlanRequest)
from gait_planner.planning_select import (choose_direction, core_module, for_running_robot,
                                          known_robots, known_systems, list_gaits, resolve,
                                          select_gait, simulate_cycle, target_model,
                                          unit_grid, warm_up)

__all__ = [
    'MAX_AMPLITUDE_SCALE',
    'MAX_KNOTS',
    'MESSAGE_LIMIT',
    'VELOCITY_TOL',
    'GaitListing',
    'GaitSummary',
    'MeasuredMotion',
    'Plan',
    'PlanError',
    'PlanRequest',
    'PlannerOverrides',
    'body_velocity_from_twist',
    'choose_direction',
    'elide',
    'for_running_robot',
    'known_robots',
    'known_systems',
    'list_gaits',
    'plan_gait',
    'warm_up',
]

#: Bounds of a request: amplitude scale, knots of one trajectory. The period's are the gaits'
#: (MIN_PERIOD, MAX_PERIOD); a system without a robot file has no velocity limit to bound it.
MAX_AMPLITUDE_SCALE = 10.0
MAX_KNOTS = 200_000
#: Largest spacing (s) of the prediction grid.
_PREDICTION_SPACING = 0.06
#: A measured or predicted body velocity below this norm (m/s, rad/s) counts as rest.
VELOCITY_TOL = 1e-3


class _Timed:
    """A unit-period gait (period 2*pi) run at another period, by exact time scaling."""

    def __init__(self, unit: Any, period: float) -> None:
        self.unit = unit
        self.period = float(period)
        self.omega = 2 * math.pi / self.period
        self.name = getattr(unit, 'name', 'gait')

    def r(self, t: np.ndarray) -> np.ndarray:
        return self.unit.r(self.omega * np.asarray(t, float))

    def r_dot(self, t: np.ndarray) -> np.ndarray:
        return self.omega * self.unit.r_dot(self.omega * np.asarray(t, float))

    def r_ddot(self, t: np.ndarray) -> np.ndarray:
        return self.omega ** 2 * self.unit.r_ddot(self.omega * np.asarray(t, float))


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


def _check_singular_path(model: Any, t: np.ndarray, r: np.ndarray, what: str) -> float:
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


def body_velocity_from_twist(group: str, twist: Any) -> np.ndarray:
    """
    Return the body velocity xi of a fiber group from a body-frame twist.

    :param group: 'SE(2)', 'SO(2)' or 'SO(3)'.
    :param twist: ``(vx, vy, vz, wx, wy, wz)`` in the body frame (nav_msgs/Odometry).
    :returns: xi in the group's algebra coordinates: SE(2) ``(vx, vy, wz)``, SO(2) ``(wz,)``,
        SO(3) ``(wx, wy, wz)`` (``R_dot = R hat(xi)``).
    :raises PlanError: on a twist that is not six finite numbers or an unknown group.
    """
    tw = np.asarray(twist, dtype=float).ravel()
    if tw.size != 6 or not np.all(np.isfinite(tw)):
        raise PlanError('the measured twist must be six finite numbers.')
    index = {'SE(2)': [0, 1, 5], 'SO(2)': [5], 'SO(3)': [3, 4, 5]}.get(group)
    if index is None:
        raise PlanError(f'no body velocity for the fiber group {group!r}.')
    return tw[index]


def _vector(values: Any) -> str:
    return '[' + ', '.join(f'{float(v):.4g}' for v in np.ravel(values)) + ']'


def _initial_momentum(model: Any, joints: JointSpec, q0: np.ndarray | None,
                      motion: MeasuredMotion | None, notes: list[str]) -> np.ndarray:
    """
    Return the scaled momentum rho0 the prediction starts from; note how it was found.

    From the measured body velocity and joint state by eq. 5.9 (``simulate.
    momentum_from_velocity``); zero, and said so, when no twist or joint state is measured.
    A measured velocity the model cannot explain (a body moving although its system has no
    momentum, for one) is reported, not hidden.
    """
    p = int(model.l - model.k) if model.has_momentum else 0
    rho0 = np.zeros(p)
    if motion is None or motion.twist is None or q0 is None:
        if p:
            if motion is None:
                why = 'no measured body velocity'
            else:
                why = motion.missing if motion.twist is None else 'no joint state'
            notes.append(f'{why}: the initial momentum is assumed zero (start at rest)')
        return rho0
    xi = body_velocity_from_twist(model.group.name, motion.twist)
    qdot = np.array([float(motion.joint_velocities.get(n, 0.0)) for n in joints.names])
    if not np.all(np.isfinite(qdot)):
        raise PlanError('the measured joint velocities are not finite.')
    r = joints.to_base(q0[:, None])[:, 0]
    rho, unexplained = core_module('gait_mechanics.simulate').momentum_from_velocity(
        model, r, qdot / joints.gain, xi)
    if np.linalg.norm(unexplained) > VELOCITY_TOL + 0.01 * np.linalg.norm(xi):
        if p:
            notes.append(f'model violated: the measured body velocity {_vector(xi)} is not '
                         f'-A r_dot + Gamma_bar rho for any rho (unexplained '
                         f'{_vector(unexplained)}); the prediction starts from the best fit')
        else:
            notes.append(f'model violated: the body moves at {_vector(xi)}, but the '
                         f'{model.system_type.replace("_", " ")} model has no momentum '
                         f'(unexplained {_vector(unexplained)}); the prediction assumes none')
    if np.linalg.norm(qdot) > VELOCITY_TOL:
        notes.append(f'the joints were moving ({_vector(qdot)}) when planned: the approach '
                     'assumes they are at rest')
    if p:
        rho0 = rho
        notes.append(f'initial momentum rho = {_vector(rho)} from the measured body velocity '
                     f'{_vector(xi)}')
    return rho0


def _glide(group: str, xi: np.ndarray, rho: np.ndarray | None) -> str:
    """Return how the body keeps moving after the trajectory ('' when it comes to rest)."""
    if rho is None or np.linalg.norm(xi) <= VELOCITY_TOL:
        return ''
    speed = (f'{math.hypot(xi[0], xi[1]):.3f} m/s and {abs(xi[2]):.3f} rad/s'
             if group == 'SE(2)' else f'{float(np.linalg.norm(xi)):.3f} rad/s')
    return (f'the body keeps gliding at {speed} after the joints rest (predicted momentum '
            f'rho = {_vector(rho)}; no friction in the model)')


def _number(value: float, name: str) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise PlanError(f'{name}: must be finite, got {value!r}.')
    return value


def plan_gait(request: PlanRequest, *, current_joints: dict[str, float] | None = None,
              overrides: PlannerOverrides | None = None,
              motion: MeasuredMotion | None = None) -> Plan:
    """
    Plan a request: validate it, sample the gait into knots, prepend the approach, predict.

    :param request: the PlanGait fields.
    :param current_joints: measured joint positions by name (the approach starts there; when
        unknown the approach starts at the gait's start, at rest).
    :param overrides: the node's parameters.
    :param motion: the measured body twist and joint velocities: the prediction starts from
        the momentum they show (eq. 5.9), e.g. a snakeboard still gliding after the previous
        gait; without them from zero momentum (the message says so).
    :returns: the plan.
    :raises PlanError: When the request is invalid or cannot be planned (message says why).
    """
    errors = core_module('gait_mechanics.errors')
    try:
        return _plan(request, overrides or PlannerOverrides(), current_joints, motion)
    except (errors.ModelError, errors.GaitError) as exc:
        raise PlanError(f'cannot plan this request: {elide(exc, 400, quote=False)}') from exc


def _plan(request: PlanRequest, overrides: PlannerOverrides,
          current_joints: dict[str, float] | None, motion: MeasuredMotion | None) -> Plan:
    target = resolve(request.robot, request.system, overrides)
    period_req = _number(request.period, 'period')
    scale = _number(request.amplitude_scale, 'amplitude_scale') or 1.0
    from gait_mechanics.gaits.base import MAX_PERIOD, MIN_PERIOD  # the gaits' own bounds

    if not (period_req == 0.0 or MIN_PERIOD <= period_req <= MAX_PERIOD):
        raise PlanError(f'period: must be in [{MIN_PERIOD:g}, {MAX_PERIOD:g}] seconds (0 = the '
                        f'default), got {period_req!r}.')
    if not 0.0 < scale <= MAX_AMPLITUDE_SCALE:
        raise PlanError(f'amplitude_scale: must be in (0, {MAX_AMPLITUDE_SCALE:g}] (0 = 1.0), '
                        f'got {scale!r}.')
    cycles = int(request.cycles)
    if not 1 <= cycles <= target.max_cycles:
        raise PlanError(f'cycles: must be between 1 and {target.max_cycles}, got {cycles}.')
    model = target_model(target)
    gait, label, sim_or_key = select_gait(request, target, model, scale)
    joints = target.joints or JointSpec.identity(tuple(model.base_coordinates))
    # The path at period 2*pi (cached per gait): positions, rates (scale with the period).
    unit = gait
    grid = unit_grid(model, unit, None if hasattr(sim_or_key, 'net') else sim_or_key)
    s = grid.s
    t_min, binding = shortest_period(joints, grid.r_dot, grid.r_ddot)
    if t_min > MAX_PERIOD:
        # No allowed period respects the rate limits: stretching the period beyond the gaits'
        # bound would check the path at absurd times (t = 1e27 s for a gait with a pole).
        raise PlanError(f'the gait {getattr(gait, "name", "")!r} needs a period of at least '
                        f'{t_min:.4g} s for the {binding}, more than the longest allowed '
                        f'({MAX_PERIOD:g} s); scale it down (amplitude_scale) or smooth it.')
    notes = []
    if period_req == 0.0:
        period = target.default_period
        if period < t_min:
            period = math.ceil(t_min * 1.001 * 100.0) / 100.0
            notes.append(f'default period {target.default_period:g} s stretched to '
                         f'{period:g} s for the {binding}')
    else:
        period = period_req
        if period < t_min * (1.0 - 1e-9):
            raise PlanError(
                f'period: {period:g} s is too short for the {binding}: the shortest feasible '
                f'period is {math.ceil(t_min * 1000.0) / 1000.0:.3f} s.')
    gait = _Timed(unit, period)
    t_check = s * (period / (2 * math.pi))
    gait_name = f'the gait {getattr(gait, "name", "")!r}'
    r_check = grid.r  # = gait.r(t_check): the same phases
    if not np.all(np.isfinite(r_check)):
        raise PlanError(f'{gait_name} is not finite along its path.')
    _check_positions(joints, t_check, joints.to_joints(r_check), gait_name)
    gait_dist = _check_singular_path(model, t_check, r_check, gait_name)
    sim = sim_or_key if hasattr(sim_or_key, 'net') else simulate_cycle(model, unit, sim_or_key)
    # Approach from the current joints (at rest) to the gait's start state.
    q1 = joints.to_joints(gait.r(np.array([0.0])))[:, 0]
    v1 = joints.gain * gait.r_dot(np.array([0.0]))[:, 0]
    a1 = joints.gain * gait.r_ddot(np.array([0.0]))[:, 0]
    known = current_joints or {}
    measured_q0 = None
    if all(n in known for n in joints.names):
        q0 = np.array([float(known[n]) for n in joints.names])
        if not np.all(np.isfinite(q0)):
            raise PlanError('the current joint state is not finite.')
        measured_q0 = q0
    else:
        q0 = q1.copy()
        notes.append('no joint state known: the approach starts at the gait start')
    app = approach(joints, q0, q1, v1, a1, min_duration=1.0)
    if app is None:
        raise PlanError('cannot reach the gait start from the current joints '
                        f'{np.round(q0, 4).tolist()} within the joint limits.')
    Ta = app.duration
    # Departure from the gait's end state to rest: a cycle ends moving, and stopping in zero
    # time would ask the joints for unbounded acceleration.
    Tg = cycles * period
    qe = joints.to_joints(gait.r(np.array([Tg])))[:, 0]
    ve = joints.gain * gait.r_dot(np.array([Tg]))[:, 0]
    ae = joints.gain * gait.r_ddot(np.array([Tg]))[:, 0]
    dep = departure(joints, qe, ve, ae)
    if dep is None:
        raise PlanError('cannot bring the joints to rest after the gait within the joint '
                        'limits.')
    Td = dep.duration
    spacing = target.knot_spacing
    if (Ta + Tg + Td) / spacing > MAX_KNOTS:
        raise PlanError(f'the trajectory would have more than {MAX_KNOTS} knots '
                        f'({cycles} x {period:g} s at {spacing:g} s spacing); ask for fewer '
                        'cycles or a shorter period.')
    n_a = max(2, math.ceil(Ta / spacing))
    n_g = max(8, math.ceil(period / spacing))
    t_a = np.linspace(0.0, Ta, n_a + 1)
    t_g = np.linspace(0.0, cycles * period, cycles * n_g + 1)
    qa, va, aa = quintic(q0, q1, v1, a1, Ta, t_a)
    _check_positions(joints, t_a, qa, 'the approach')
    r_g = gait.r(t_g)
    qg = joints.to_joints(r_g)
    vg = joints.gain[:, None] * gait.r_dot(t_g)
    ag = joints.gain[:, None] * gait.r_ddot(t_g)
    n_d = max(2, math.ceil(Td / spacing))
    t_d = np.linspace(0.0, Td, n_d + 1)
    qd, vd, ad = dep.sample(qe, ve, ae, t_d)
    _check_positions(joints, t_d, qd, 'the departure')
    times = np.concatenate([t_a, Ta + t_g[1:], Ta + Tg + t_d[1:]])
    q = np.concatenate([qa, qg[:, 1:], qd[:, 1:]], axis=1)
    v = np.concatenate([va, vg[:, 1:], vd[:, 1:]], axis=1)
    a = np.concatenate([aa, ag[:, 1:], ad[:, 1:]], axis=1)
    dist = min(_check_singular_path(model, t_a, joints.to_base(qa), 'the approach'),
               gait_dist,
               _check_singular_path(model, t_d, joints.to_base(qd), 'the departure'))
    # Prediction over the whole trajectory, approach included (eqs. 5.7-5.9), on a grid
    # of at most _PREDICTION_SPACING seconds (the curve is smooth; the cubic Hermite
    # interpolation of predict_motion is far inside the tolerance there).
    n_pa = max(8, math.ceil(Ta / _PREDICTION_SPACING))
    n_pg = max(48, math.ceil(period / _PREDICTION_SPACING))
    tp_a = np.linspace(0.0, Ta, n_pa + 1)
    tp_g = np.linspace(0.0, cycles * period, cycles * n_pg + 1)
    qpa, vpa, _ = quintic(q0, q1, v1, a1, Ta, tp_a)
    tp_d = np.linspace(0.0, Td, max(8, math.ceil(Td / _PREDICTION_SPACING)) + 1)
    qpd, vpd, _ = dep.sample(qe, ve, ae, tp_d)
    t_pred = np.concatenate([tp_a, Ta + tp_g[1:], Ta + Tg + tp_d[1:]])
    r = np.concatenate([joints.to_base(qpa), gait.r(tp_g)[:, 1:], joints.to_base(qpd)[:, 1:]],
                       axis=1)
    r_dot = np.concatenate([vpa / joints.gain[:, None], gait.r_dot(tp_g)[:, 1:],
                            vpd[:, 1:] / joints.gain[:, None]], axis=1)
    simulate_mod = core_module('gait_mechanics.simulate')
    errors = core_module('gait_mechanics.errors')
    # The body may still move from the previous motion (a mixed system glides on without
    # friction): the prediction starts from the measured momentum, not from rest.
    rho0 = _initial_momentum(model, joints, measured_q0, motion, notes)
    try:
        pred = simulate_mod.predict_motion(model, t_pred, r, r_dot=r_dot, substeps=1,
                                           rho0=rho0)
    except errors.GaitError as exc:
        raise PlanError(f'prediction failed: {exc}') from exc
    if not np.all(np.isfinite(pred.g)):
        raise PlanError('prediction failed: the motion is not finite (singular shape).')
    cycle_idx = n_pa + np.arange(1, cycles + 1) * n_pg
    bounds = np.asarray(pred.g)[n_pa + np.arange(0, cycles + 1) * n_pg]
    group = model.group
    cycle_disp = np.array([group.coords(np.linalg.solve(group.matrix(bounds[k]),
                                                        group.matrix(bounds[k + 1])))
                           for k in range(cycles)], dtype=float)
    xi_end = np.asarray(pred.xi)[-1]
    glide = _glide(group.name, xi_end, None if pred.rho is None else pred.rho[:, -1])
    rest = 'until the joints rest' if glide else 'to rest'
    msg = [f'{label} for {target.robot or target.system}: {cycles} cycle(s) of {period:g} s '
           f'after a {Ta:.3f} s approach ({app.limited_by}), then {Td:.3f} s {rest}; '
           f'{times.size - 1} knots']
    if label.startswith('direction goal'):
        msg[0] = f'{label}; {cycles} cycle(s) of {period:g} s after a {Ta:.3f} s approach'
    msg.extend(notes)
    if glide:
        msg.append(glide)
    return Plan(
        robot=target.robot, system=target.system, gait=getattr(gait, 'name', 'gait'),
        message='; '.join(msg) + '.', joint_names=joints.names, times=times[1:],
        positions=q[:, 1:].T, velocities=v[:, 1:].T, accelerations=a[:, 1:].T,
        approach_duration=Ta, period=period, cycles=cycles, departure_duration=Td,
        fiber_coordinates=tuple(model.fiber_coordinates), group=model.group.name,
        path_times=t_pred, path_poses=np.asarray(pred.g),
        net_displacement_per_cycle=tuple(float(x) for x in sim.net),
        net_displacement=tuple(float(x) for x in pred.g[-1]),
        i_geo=tuple(float(x) for x in sim.I_geo), i_dyn=tuple(float(x) for x in sim.I_dyn),
        gait_type=str(sim.gait_type), min_singular_distance=dist,
        cycle_poses=np.asarray(pred.g)[cycle_idx], cycle_displacements=cycle_disp,
        initial_momentum=tuple(float(x) for x in rho0),
        final_body_velocity=tuple(float(x) for x in xi_end))
