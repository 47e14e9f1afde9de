"""
Gait planning for a robot or a bare system: the pure logic behind the planner node.

No ROS here (the node in :mod:`gait_planner.planner_node` is a thin adapter): a
:class:`PlanRequest` (the fields of gait_interfaces/PlanGait) plus the current joint state
give a :class:`Plan` (joint trajectory knots with positions, velocities and accelerations,
the approach from the current joints, and the core's prediction of the body motion), or a
:class:`PlanError` whose message says what is wrong and how to fix it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import importlib
import math
import re
import threading
from typing import Any

import numpy as np

from gait_planner.planning_approach import approach, JointSpec, quintic, shortest_period

__all__ = [
    'MAX_AMPLITUDE_SCALE',
    'MAX_KNOTS',
    'MAX_PERIOD',
    'GaitListing',
    'GaitSummary',
    'Plan',
    'PlanError',
    'PlanRequest',
    'PlannerOverrides',
    'choose_direction',
    'known_robots',
    'known_systems',
    'list_gaits',
    'plan_gait',
    'warm_up',
]


class PlanError(ValueError):
    """A plan request is invalid or cannot be planned (the message says why)."""


@dataclass(frozen=True)
class PlanRequest:
    """The fields of a gait_interfaces/PlanGait request (and of an ExecuteGait goal)."""

    robot: str = ''
    system: str = ''
    gait: str = ''
    expressions: tuple[str, ...] = ()
    period: float = 0.0
    cycles: int = 1
    amplitude_scale: float = 0.0
    direction_goal: str = ''


@dataclass(frozen=True)
class PlannerOverrides:
    """Node parameters; zero values mean 'use the robot file's planner settings'."""

    robot: str = ''
    default_period: float = 0.0
    knot_spacing: float = 0.0
    max_cycles: int = 0


@dataclass(frozen=True)
class GaitSummary:
    """One library gait as gait_interfaces/GaitInfo describes it."""

    name: str
    system: str
    description: str = ''
    source: str = ''
    claim: str = ''
    gait_type: str = ''
    reconstruction: bool = False
    expressions: tuple[str, ...] = ()


@dataclass(frozen=True)
class GaitListing:
    """The answer of :func:`list_gaits`."""

    gaits: tuple[GaitSummary, ...]
    message: str = ''


@dataclass(frozen=True)
class Plan:
    """
    A planned joint trajectory and the core's prediction of the motion it causes.

    Knot arrays have shape (N,) for ``times`` (seconds from the trajectory start) and (N, J)
    for ``positions``, ``velocities`` and ``accelerations`` (joint units, joint order of
    ``joint_names``). ``path_times`` (P,) and ``path_poses`` (P, l) are the predicted fiber
    pose over the whole trajectory, approach included, starting at the identity.
    """

    robot: str
    system: str
    gait: str
    message: str
    joint_names: tuple[str, ...]
    times: Any
    positions: Any
    velocities: Any
    accelerations: Any
    approach_duration: float
    period: float
    cycles: int
    fiber_coordinates: tuple[str, ...]
    group: str
    path_times: Any
    path_poses: Any
    net_displacement_per_cycle: tuple[float, ...]
    net_displacement: tuple[float, ...]
    i_geo: tuple[float, ...]
    i_dyn: tuple[float, ...]
    gait_type: str
    min_singular_distance: float
    cycle_poses: Any = field(default=None)
    #: Predicted displacement of each cycle, g_k^-1 g_(k+1) (cycles, l).
    cycle_displacements: Any = field(default=None)

    @property
    def duration(self) -> float:
        """Return the duration of the whole trajectory in seconds."""
        return float(self.times[-1])


_LOCK = threading.RLock()
_MODELS: dict[Any, Any] = {}
_SIMULATIONS: dict[Any, Any] = {}
_SCALED: dict[Any, Any] = {}
#: Settings of a bare system (no robot file): the schema's defaults.
_BARE_PERIOD, _BARE_SPACING, _BARE_MAX_CYCLES = 4.0, 0.02, 50
#: Bounds of a request: seconds per cycle, amplitude scale, knots of one trajectory.
MAX_PERIOD = 600.0
MAX_AMPLITUDE_SCALE = 10.0
MAX_KNOTS = 200_000
#: Largest spacing (s) of the prediction grid.
_PREDICTION_SPACING = 0.06
_DIRECTION = re.compile(r'^\s*([+-]?)\s*([A-Za-z_][A-Za-z0-9_]*)\s*$')


def _core_module(name: str) -> Any:
    """Import a mechanics-core module, or raise PlanError saying the core is not available."""
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise PlanError(f'mechanics core not available: {exc}') from exc


def known_systems() -> tuple[str, ...]:
    """Return the mechanics-core system ids."""
    return tuple(_core_module('gait_planner.catalog').SYSTEM_IDS)


def known_robots() -> tuple[str, ...]:
    """Return the robot configuration ids (empty when gait_bringup is not installed)."""
    try:
        from gait_bringup.robot_config import list_robots
    except ImportError:
        return ()
    return tuple(list_robots())


@dataclass(frozen=True)
class _Target:
    """What a request plans for: the system, its model inputs, joints and settings."""

    robot: str
    system: str
    params: tuple[tuple[str, float], ...]
    parameter_set: str | None
    joints: JointSpec | None
    default_period: float
    knot_spacing: float
    max_cycles: int


def _resolve(robot: str, system: str, overrides: PlannerOverrides) -> _Target:
    """Return the target of a request (robot file, bare system, or the node's robot)."""
    if not robot and not system:
        robot = overrides.robot
    if not robot and not system:
        raise PlanError('give a robot or a system; known robots: '
                        f'{", ".join(known_robots())}; known systems: '
                        f'{", ".join(known_systems())}.')
    if robot:
        try:
            from gait_bringup.robot_config import load_robot, RobotConfigError
        except ImportError as exc:  # pragma: no cover - gait_bringup is part of the suite
            raise PlanError(f'robot configurations not available: {exc}') from exc
        try:
            config = load_robot(robot)
        except RobotConfigError as exc:
            raise PlanError(str(exc)) from exc
        if system and system != config.system:
            raise PlanError(f'system: robot {robot!r} is a {config.system!r}, not {system!r}; '
                            'give one of robot and system.')
        return _Target(
            config.robot, config.system, tuple(sorted(config.parameters.items())),
            config.parameter_set, JointSpec.from_robot(config),
            overrides.default_period or config.planner.default_period,
            overrides.knot_spacing or config.planner.knot_spacing,
            overrides.max_cycles or config.planner.max_cycles)
    if system not in known_systems():
        raise PlanError(f'system: unknown system {system!r}; known systems: '
                        f'{", ".join(known_systems())}.')
    return _Target('', system, (), None, None, overrides.default_period or _BARE_PERIOD,
                   overrides.knot_spacing or _BARE_SPACING,
                   overrides.max_cycles or _BARE_MAX_CYCLES)


def _model(target: _Target) -> Any:
    key = (target.system, target.params, target.parameter_set)
    with _LOCK:
        model = _MODELS.get(key)
        if model is None:
            load_model = _core_module('gait_planner.model').load_model
            errors = _core_module('gait_planner.errors')
            try:
                model = load_model(target.system, params=dict(target.params) or None,
                                   parameter_set=target.parameter_set)
            except errors.ModelError as exc:
                raise PlanError(f'model of {target.system}: {exc}') from exc
            _MODELS[key] = model
        return model


def _specs(system: str) -> tuple[Any, ...]:
    gaits = _core_module('gait_planner.gaits')
    errors = _core_module('gait_planner.errors')
    try:
        return tuple(gaits.library_gaits(system))
    except errors.GaitError as exc:
        raise PlanError(str(exc)) from exc


def _simulate(model: Any, gait: Any, key: Any) -> Any:
    """
    Simulate one cycle from rest at the identity (cached).

    The net motion per cycle does not depend on the period: the reduced equations are
    invariant under time scaling when rho starts at 0.
    """
    full_key = (model.system_id, tuple(sorted(model.parameters.items())), key)
    with _LOCK:
        result = _SIMULATIONS.get(full_key)
    if result is None:
        simulate = _core_module('gait_planner.simulate').simulate
        errors = _core_module('gait_planner.errors')
        try:
            result = simulate(model, gait, 1)
        except errors.GaitError as exc:
            raise PlanError(str(exc)) from exc
        with _LOCK:
            _SIMULATIONS[full_key] = result
    return result


def warm_up(robot: str) -> None:
    """
    Load a robot's configuration, compile its model and simulate its library gaits now.

    :raises PlanError: When the robot or its model cannot be loaded.
    """
    target = _resolve(robot, '', PlannerOverrides())
    model = _model(target)
    for spec in _specs(target.system):
        for reverse in (False, True):
            gait = spec.gait.reversed() if reverse else spec.gait
            try:
                _simulate(model, gait, (spec.name, reverse, 1.0))
            except PlanError:
                continue


def list_gaits(robot: str, system: str, *, default_robot: str = '') -> GaitListing:
    """
    Return the library gaits of a robot's or a system's model.

    Both empty: no gaits (the ListGaits convention: systems and robots only).

    :raises PlanError: On an unknown robot or system, or when the library is not available.
    """
    if not robot and not system:
        return GaitListing((), 'give a robot or a system to list its gaits')
    target = _resolve(robot, system, PlannerOverrides(robot=default_robot))
    out = []
    for spec in _specs(target.system):
        exprs = tuple(getattr(spec.gait, 'expressions', ()) or ())
        sign = {1: '+', -1: '-'}.get(spec.claim.sign, '')
        out.append(GaitSummary(
            name=spec.name, system=target.system, description=spec.description,
            source=spec.source, claim=f'{sign}{spec.claim.direction}',
            gait_type=spec.claim.gait_class, reconstruction=bool(spec.reconstruction),
            expressions=exprs))
    where = f'robot {target.robot}' if target.robot else f'system {target.system}'
    return GaitListing(tuple(out), f'{len(out)} library gaits of {where} ({target.system})')


def _parse_goal(goal: str, coordinates: tuple[str, ...]) -> tuple[int, int]:
    match = _DIRECTION.match(goal)
    valid = ', '.join(f'{s}{c}' for c in coordinates for s in '+-')
    if not match or match.group(2) not in coordinates:
        raise PlanError(f'direction_goal: {goal!r} is not a direction of this system; '
                        f'valid goals: {valid}.')
    return (-1 if match.group(1) == '-' else 1), coordinates.index(match.group(2))


def choose_direction(model: Any, goal: str, scale: float = 1.0) -> tuple[Any, str, Any]:
    """
    Pick the library gait (or its reversal) whose net motion per cycle points along ``goal``.

    The score of a candidate is the cosine between its net motion per cycle (fiber
    coordinates, starting at the identity at rest) and the goal axis; reversals are simulated
    too (for systems with momentum a reversed gait need not undo the motion).

    :returns: (gait, description of the choice, one-cycle simulation result).
    :raises PlanError: on a bad goal or when no gait moves that way.
    """
    sign, axis = _parse_goal(goal, tuple(model.fiber_coordinates))
    best = None
    for spec in _specs(model.system_id):
        for reverse in (False, True):
            gait = spec.gait.reversed() if reverse else spec.gait
            gait = _scaled(model, gait, (spec.name, reverse), scale)
            try:
                result = _simulate(model, gait, (spec.name, reverse, scale))
            except PlanError:
                continue
            net = np.asarray(result.net, float)
            norm = float(np.linalg.norm(net))
            along = sign * float(net[axis])
            if norm < 1e-9 or along <= 1e-9:
                continue
            score = (along / norm, along)
            if best is None or score > best[0]:
                best = (score, spec, reverse, gait, result)
    if best is None:
        raise PlanError(f'direction_goal {goal!r}: no library gait of {model.system_id} '
                        '(nor its reversal) moves that way.')
    (cosine, _), spec, reverse, gait, result = best
    pairs = zip(model.fiber_coordinates, result.net, strict=True)
    shown = ', '.join(f'{c}={v:+.4g}' for c, v in pairs)
    how = f'{spec.name!r} reversed' if reverse else f'{spec.name!r}'
    return gait, (f'direction goal {goal}: chose {how} (net per cycle {shown}; alignment '
                  f'{cosine:.3f})'), result


def _select_gait(request: PlanRequest, target: _Target, model: Any,
                 scale: float) -> tuple[Any, str, Any]:
    """Return (gait at period 2*pi, label, simulation cache key or a direction's result)."""
    given = [bool(request.gait), bool(request.expressions), bool(request.direction_goal)]
    if sum(given) != 1:
        raise PlanError('give exactly one of gait, expressions or direction_goal '
                        f'(got {sum(given)}); list the gaits with ListGaits.')
    errors = _core_module('gait_planner.errors')
    if request.direction_goal:
        return choose_direction(model, request.direction_goal, scale)
    if request.gait:
        name, reverse = request.gait, False
        specs = _specs(target.system)
        names = [s.name for s in specs]
        if name not in names and name.endswith('_reversed') and name[:-9] in names:
            name, reverse = name[:-9], True
        if name not in names:
            raise PlanError(f'gait: unknown gait {request.gait!r} for {target.system}; '
                            f'known gaits: {", ".join(names)}.')
        spec = specs[names.index(name)]
        gait = spec.gait.reversed() if reverse else spec.gait
        key: Any = (name, reverse, scale)
        label = f'{request.gait!r}'
    else:
        gaits = _core_module('gait_planner.gaits')
        try:
            gait = gaits.expression_gait(target.system, request.expressions,
                                         params=dict(target.params) or None,
                                         parameter_set=target.parameter_set)
        except errors.GaitError as exc:
            raise PlanError(f'expressions: {exc}') from exc
        key = ('expressions', tuple(request.expressions), scale)
        label = 'the expression gait'
    gait = _scaled(model, gait, key[:-1], scale)
    return gait, f'planned {label}', key


def _scaled(model: Any, gait: Any, key: Any, scale: float) -> Any:
    """
    Return the gait at period 2*pi and amplitude ``scale``.

    Cached: rebuilding an expression gait recompiles its expressions.
    """
    if scale == 1.0 and abs(float(gait.period) - 2 * math.pi) < 1e-12:
        return gait
    full_key = (model.system_id, key, scale)
    with _LOCK:
        cached = _SCALED.get(full_key)
        if cached is None:
            cached = gait.with_(scale=scale, period=2 * math.pi)
            if len(_SCALED) > 256:
                _SCALED.clear()
            _SCALED[full_key] = cached
        return cached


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


def _number(value: float, name: str) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise PlanError(f'{name}: must be finite, got {value!r}.')
    return value


def plan_gait(request: PlanRequest, *, current_joints: dict[str, float] | None = None,
              overrides: PlannerOverrides | None = None) -> Plan:
    """
    Plan a request: validate it, sample the gait into knots, prepend the approach, predict.

    :param request: the PlanGait fields.
    :param current_joints: measured joint positions by name (the approach starts there; when
        unknown the approach starts at the gait's start, at rest).
    :param overrides: the node's parameters.
    :returns: the plan.
    :raises PlanError: When the request is invalid or cannot be planned (message says why).
    """
    errors = _core_module('gait_planner.errors')
    try:
        return _plan(request, overrides or PlannerOverrides(), current_joints)
    except (errors.ModelError, errors.GaitError) as exc:
        text = str(exc)
        raise PlanError(f'cannot plan this request: {text[:400]}'
                        f'{" ..." if len(text) > 400 else ""}') from exc


def _plan(request: PlanRequest, overrides: PlannerOverrides,
          current_joints: dict[str, float] | None) -> Plan:
    target = _resolve(request.robot, request.system, overrides)
    period_req = _number(request.period, 'period')
    scale = _number(request.amplitude_scale, 'amplitude_scale') or 1.0
    if not 0.0 <= period_req <= MAX_PERIOD:
        raise PlanError(f'period: must be in (0, {MAX_PERIOD:g}] seconds (0 = the default), '
                        f'got {period_req!r}.')
    if not 0.0 < scale <= MAX_AMPLITUDE_SCALE:
        raise PlanError(f'amplitude_scale: must be in (0, {MAX_AMPLITUDE_SCALE:g}] (0 = 1.0), '
                        f'got {scale!r}.')
    cycles = int(request.cycles)
    if not 1 <= cycles <= target.max_cycles:
        raise PlanError(f'cycles: must be between 1 and {target.max_cycles}, got {cycles}.')
    model = _model(target)
    gait, label, sim_or_key = _select_gait(request, target, model, scale)
    joints = target.joints or JointSpec.identity(tuple(model.base_coordinates))
    # The path at period 2*pi: positions (checked once), rates (scale with the period).
    unit = gait
    s = np.unique(np.concatenate([np.linspace(0.0, 2 * math.pi, 1201), unit.breakpoints(1)]))
    t_min, binding = shortest_period(joints, unit.r_dot(s), unit.r_ddot(s))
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
    r_check = gait.r(t_check)
    if not np.all(np.isfinite(r_check)):
        raise PlanError(f'{gait_name} is not finite along its path.')
    _check_positions(joints, t_check, joints.to_joints(r_check), gait_name)
    gait_dist = _check_singular_path(model, t_check, r_check, gait_name)
    sim = sim_or_key if hasattr(sim_or_key, 'net') else _simulate(model, unit, sim_or_key)
    # Approach from the current joints (at rest) to the gait's start state.
    q1 = joints.to_joints(gait.r(np.array([0.0])))[:, 0]
    v1 = joints.gain * gait.r_dot(np.array([0.0]))[:, 0]
    a1 = joints.gain * gait.r_ddot(np.array([0.0]))[:, 0]
    known = current_joints or {}
    if all(n in known for n in joints.names):
        q0 = np.array([float(known[n]) for n in joints.names])
        if not np.all(np.isfinite(q0)):
            raise PlanError('the current joint state is not finite.')
    else:
        q0 = q1.copy()
        notes.append('no joint state known: the approach starts at the gait start')
    app = approach(joints, q0, q1, v1, a1, min_duration=1.0)
    if app is None:
        raise PlanError('cannot reach the gait start from the current joints '
                        f'{np.round(q0, 4).tolist()} within the joint limits.')
    Ta = app.duration
    spacing = target.knot_spacing
    if (Ta + cycles * period) / spacing > MAX_KNOTS:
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
    times = np.concatenate([t_a, Ta + t_g[1:]])
    q = np.concatenate([qa, qg[:, 1:]], axis=1)
    v = np.concatenate([va, vg[:, 1:]], axis=1)
    a = np.concatenate([aa, ag[:, 1:]], axis=1)
    dist = min(_check_singular_path(model, t_a, joints.to_base(qa), 'the approach'),
               gait_dist)
    # Prediction over the whole trajectory, approach included (eqs. 5.7-5.9), on a grid
    # of at most _PREDICTION_SPACING seconds (the curve is smooth; the cubic Hermite
    # interpolation of predict_motion is far inside the tolerance there).
    n_pa = max(8, math.ceil(Ta / _PREDICTION_SPACING))
    n_pg = max(48, math.ceil(period / _PREDICTION_SPACING))
    tp_a = np.linspace(0.0, Ta, n_pa + 1)
    tp_g = np.linspace(0.0, cycles * period, cycles * n_pg + 1)
    qpa, vpa, _ = quintic(q0, q1, v1, a1, Ta, tp_a)
    t_pred = np.concatenate([tp_a, Ta + tp_g[1:]])
    r = np.concatenate([joints.to_base(qpa), gait.r(tp_g)[:, 1:]], axis=1)
    r_dot = np.concatenate([vpa / joints.gain[:, None], gait.r_dot(tp_g)[:, 1:]], axis=1)
    simulate_mod = _core_module('gait_planner.simulate')
    errors = _core_module('gait_planner.errors')
    try:
        pred = simulate_mod.predict_motion(model, t_pred, r, r_dot=r_dot, substeps=1)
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
    msg = [f'{label} for {target.robot or target.system}: {cycles} cycle(s) of {period:g} s '
           f'after a {Ta:.3f} s approach ({app.limited_by}); {times.size - 1} knots']
    if label.startswith('direction goal'):
        msg[0] = f'{label}; {cycles} cycle(s) of {period:g} s after a {Ta:.3f} s approach'
    msg.extend(notes)
    return Plan(
        robot=target.robot, system=target.system, gait=getattr(gait, 'name', 'gait'),
        message='; '.join(msg) + '.', joint_names=joints.names, times=times[1:],
        positions=q[:, 1:].T, velocities=v[:, 1:].T, accelerations=a[:, 1:].T,
        approach_duration=Ta, period=period, cycles=cycles,
        fiber_coordinates=tuple(model.fiber_coordinates), group=model.group.name,
        path_times=t_pred, path_poses=np.asarray(pred.g),
        net_displacement_per_cycle=tuple(float(x) for x in sim.net),
        net_displacement=tuple(float(x) for x in pred.g[-1]),
        i_geo=tuple(float(x) for x in sim.I_geo), i_dyn=tuple(float(x) for x in sim.I_dyn),
        gait_type=str(sim.gait_type), min_singular_distance=dist,
        cycle_poses=np.asarray(pred.g)[cycle_idx], cycle_displacements=cycle_disp)
