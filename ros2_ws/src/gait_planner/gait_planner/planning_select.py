"""
Gait planning, first half: resolve a request's target and choose its gait (no ROS).

A request names a robot (a gait_bringup robot file) or a bare system; :func:`resolve` gives
the system, its model inputs, joints and planner settings.  The compiled models and the
one-cycle simulations of library gaits are cached here.  The gait is a library gait (or its
reversal), an expression gait, or the library gait that best moves along a direction goal
(:func:`choose_direction`).  :mod:`gait_planner.planning` builds the trajectory.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import importlib
import math
import re
import threading
from typing import Any, TypeVar

import numpy as np

from gait_planner.planning_approach import JointSpec
from gait_planner.planning_records import (GaitListing, GaitSummary, PlanError,
                                           PlannerOverrides, PlanRequest)

__all__ = [
    'Target',
    'UnitGrid',
    'choose_direction',
    'core_module',
    'known_robots',
    'known_systems',
    'library_specs',
    'list_gaits',
    'resolve',
    'select_gait',
    'simulate_cycle',
    'target_model',
    'unit_grid',
    'warm_up',
]


_LOCK = threading.RLock()
_MODELS: dict[Any, Any] = {}
_SIMULATIONS: dict[Any, Any] = {}
_SCALED: dict[Any, Any] = {}
_GRIDS: dict[Any, Any] = {}
#: Phases of the check grid of a gait at period 2*pi (plus its breakpoints).
_GRID_POINTS = 1201
#: Entries of the per-gait caches (scaled gaits, check grids) before they start afresh.
_CACHE_LIMIT = 256
T = TypeVar('T')


def _memo(store: dict[Any, Any], key: Any, compute: Callable[[], T],
          limit: int | None = None) -> T:
    """
    Return ``store[key]``, computed by ``compute()`` the first time.

    ``compute`` runs outside the lock (two threads may both compute; the first stored wins);
    ``limit`` empties the store when it is full.
    """
    with _LOCK:
        if key in store:
            return store[key]
    value = compute()
    with _LOCK:
        if limit is not None and len(store) >= limit:
            store.clear()
        return store.setdefault(key, value)


def _model_key(model: Any) -> tuple[Any, ...]:
    """Return what identifies a compiled model: its system and parameter values."""
    return model.system_id, tuple(sorted(model.parameters.items()))


#: Settings of a bare system (no robot file): the schema's defaults.
_BARE_PERIOD, _BARE_SPACING, _BARE_MAX_CYCLES = 4.0, 0.02, 50
_DIRECTION = re.compile(r'^\s*([+-]?)\s*([A-Za-z_][A-Za-z0-9_]*)\s*$')


def core_module(name: str) -> Any:
    """Import a mechanics-core module, or raise PlanError saying the core is not available."""
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise PlanError(f'mechanics core not available: {exc}') from exc


def known_systems() -> tuple[str, ...]:
    """Return the mechanics-core system ids."""
    return tuple(core_module('gait_mechanics.catalog').SYSTEM_IDS)


def known_robots() -> tuple[str, ...]:
    """Return the robot configuration ids (none found when gait_bringup is not installed)."""
    from gait_common.robot_config import list_robots

    return tuple(list_robots())


@dataclass(frozen=True)
class Target:
    """What a request plans for: the system, its model inputs, joints and settings."""

    robot: str
    system: str
    params: tuple[tuple[str, float], ...]
    parameter_set: str | None
    joints: JointSpec | None
    default_period: float
    knot_spacing: float
    max_cycles: int


def resolve(robot: str, system: str, overrides: PlannerOverrides) -> Target:
    """Return the target of a request (robot file, bare system, or the node's robot)."""
    if not robot and not system:
        robot = overrides.robot
    if not robot and not system:
        raise PlanError('give a robot or a system; known robots: '
                        f'{", ".join(known_robots())}; known systems: '
                        f'{", ".join(known_systems())}.')
    if robot:
        from gait_common.robot_config import load_robot, RobotConfigError

        try:
            config = load_robot(robot)
        except RobotConfigError as exc:
            raise PlanError(str(exc)) from exc
        if system and system != config.system:
            raise PlanError(f'system: robot {robot!r} is a {config.system!r}, not {system!r}; '
                            'give one of robot and system.')
        return Target(
            config.robot, config.system, tuple(sorted(config.parameters.items())),
            config.parameter_set, JointSpec.from_robot(config),
            overrides.default_period or config.planner.default_period,
            overrides.knot_spacing or config.planner.knot_spacing,
            overrides.max_cycles or config.planner.max_cycles)
    if system not in known_systems():
        raise PlanError(f'system: unknown system {system!r}; known systems: '
                        f'{", ".join(known_systems())}.')
    return Target('', system, (), None, None, overrides.default_period or _BARE_PERIOD,
                  overrides.knot_spacing or _BARE_SPACING,
                  overrides.max_cycles or _BARE_MAX_CYCLES)


def target_model(target: Target) -> Any:
    """Return the compiled model of a target (cached; PlanError on a model error)."""
    def load() -> Any:
        load_model = core_module('gait_mechanics.model').load_model
        errors = core_module('gait_mechanics.errors')
        try:
            return load_model(target.system, params=dict(target.params) or None,
                              parameter_set=target.parameter_set)
        except errors.ModelError as exc:
            raise PlanError(f'model of {target.system}: {exc}') from exc

    return _memo(_MODELS, (target.system, target.params, target.parameter_set), load)


def library_specs(system: str) -> tuple[Any, ...]:
    """Return the library gait specs of a system (PlanError on a gait error)."""
    gaits = core_module('gait_mechanics.gaits')
    errors = core_module('gait_mechanics.errors')
    try:
        return tuple(gaits.library_gaits(system))
    except errors.GaitError as exc:
        raise PlanError(str(exc)) from exc


def simulate_cycle(model: Any, gait: Any, key: Any) -> Any:
    """
    Simulate one cycle from rest at the identity (cached).

    The net motion per cycle does not depend on the period: the reduced equations are
    invariant under time scaling when rho starts at 0.
    """
    def run() -> Any:
        simulate = core_module('gait_mechanics.simulate').simulate
        errors = core_module('gait_mechanics.errors')
        try:
            return simulate(model, gait, 1)
        except errors.GaitError as exc:
            raise PlanError(str(exc)) from exc

    return _memo(_SIMULATIONS, (*_model_key(model), key), run)


@dataclass(frozen=True)
class UnitGrid:
    """A gait at period 2*pi on the planner's check grid: phases s (the times at period 2*pi)."""

    s: np.ndarray
    r: np.ndarray
    r_dot: np.ndarray
    r_ddot: np.ndarray


def unit_grid(model: Any, gait: Any, key: Any) -> UnitGrid:
    """
    Return ``gait`` (at period 2*pi) evaluated on its check grid, cached by ``key``.

    Every request for the same gait checks the same path: the period only rescales the times
    and the rates. ``key`` None (a direction goal's gait) is not cached.
    """
    def evaluate() -> UnitGrid:
        s = np.unique(np.concatenate([np.linspace(0.0, 2 * math.pi, _GRID_POINTS),
                                      gait.breakpoints(1)]))
        grid = UnitGrid(s, gait.r(s), gait.r_dot(s), gait.r_ddot(s))
        for a in (grid.s, grid.r, grid.r_dot, grid.r_ddot):
            a.setflags(write=False)  # shared between requests
        return grid

    if key is None:
        return evaluate()
    return _memo(_GRIDS, (*_model_key(model), key), evaluate, _CACHE_LIMIT)


def warm_up(robot: str) -> None:
    """
    Load a robot's configuration, compile its model and simulate its library gaits now.

    :raises PlanError: When the robot or its model cannot be loaded.
    """
    target = resolve(robot, '', PlannerOverrides())
    model = target_model(target)
    for spec in library_specs(target.system):
        for reverse in (False, True):
            gait = spec.gait.reversed() if reverse else spec.gait
            try:
                simulate_cycle(model, gait, (spec.name, reverse, 1.0))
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
    target = resolve(robot, system, PlannerOverrides(robot=default_robot))
    out = []
    for spec in library_specs(target.system):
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
    for spec in library_specs(model.system_id):
        for reverse in (False, True):
            gait = spec.gait.reversed() if reverse else spec.gait
            gait = _scaled(model, gait, (spec.name, reverse), scale)
            try:
                result = simulate_cycle(model, gait, (spec.name, reverse, scale))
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


def select_gait(request: PlanRequest, target: Target, model: Any,
                scale: float) -> tuple[Any, str, Any]:
    """Return (gait at period 2*pi, label, simulation cache key or a direction's result)."""
    given = [bool(request.gait), bool(request.expressions), bool(request.direction_goal)]
    if sum(given) != 1:
        raise PlanError('give exactly one of gait, expressions or direction_goal '
                        f'(got {sum(given)}); list the gaits with ListGaits.')
    errors = core_module('gait_mechanics.errors')
    if request.direction_goal:
        return choose_direction(model, request.direction_goal, scale)
    if request.gait:
        name, reverse = request.gait, False
        specs = library_specs(target.system)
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
        gaits = core_module('gait_mechanics.gaits')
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
    # The parameters too: an expression gait may use them, and robots of one system differ.
    return _memo(_SCALED, (*_model_key(model), key, scale),
                 lambda: gait.with_(scale=scale, period=2 * math.pi), _CACHE_LIMIT)
