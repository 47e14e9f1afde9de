"""
Gait planning, first half: resolve a request's target and choose its gait (no ROS).

A request names a robot (a gait_bringup robot file, by id) or a bare system; :func:`resolve`
gives the system, its model inputs, joints and planner settings. A request never names a
file unless the node allows its directory (:class:`PlannerOverrides`); an ExecuteGait goal
runs on the node's own robot only (:func:`for_running_robot`).  The compiled models and the
one-cycle simulations of library gaits are cached here.  The gait is a library gait (or its
reversal), an expression gait, or the library gait that best moves along a direction goal
(:func:`choose_direction`).  :mod:`gait_planner.planning` builds the trajectory.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
import difflib
import importlib
import math
import os
from pathlib import Path
import re
import threading
from typing import Any, TypeVar

import numpy as np

from gait_planner.planning_approach import JointSpec
from gait_planner.planning_records import (elide, GaitListing, GaitSummary, MESSAGE_LIMIT,
                                           PlanError, PlannerOverrides, PlanRequest)

__all__ = [
    'Target',
    'UnitGrid',
    'choose_direction',
    'core_module',
    'for_running_robot',
    'is_robot_id',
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
#: A robot id as a request gives it: a robot file's stem, never a path.
_ROBOT_ID = re.compile(r'[A-Za-z0-9_][A-Za-z0-9_.-]{0,99}')
_ROBOT_SUFFIXES = ('.yaml', '.yml')
#: Where a user finds the known robots, systems and gaits (the CLI and the service).
_LIST_HINT = 'gaitctl list, or the ListGaits service'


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


def is_robot_id(text: str) -> bool:
    """Return True when ``text`` has the shape of a robot id (a file stem, not a path)."""
    return bool(_ROBOT_ID.fullmatch(text)) and not text.endswith(_ROBOT_SUFFIXES)


def _known(name: str = '') -> str:
    """Return the known systems and robots, and the closest to a mistyped ``name``."""
    robots, systems = known_robots(), known_systems()
    text = (f'known systems: {", ".join(systems)}; known robots: {", ".join(robots)} '
            f'({_LIST_HINT})')
    close = difflib.get_close_matches(name, (*robots, *systems), n=1) \
        if 0 < len(name) <= 100 else []
    if close:
        what = 'robot' if close[0] in robots else 'system'
        text += f'; did you mean {what} {close[0]!r}?'
    return text


def _load_robot(robot: str, overrides: PlannerOverrides) -> Any:
    """
    Return the RobotConfig a request's robot field names.

    The node's own ``robot`` (an id or a path the operator set) and robot ids load; any other
    text is a path, refused before anything is read unless it lies in an allowed directory.
    """
    from gait_common.robot_config import load_robot, RobotConfigError

    own = overrides.robot
    try:
        if robot == own:
            source = own
        elif not is_robot_id(robot):
            source = _allowed_robot_file(robot, overrides.allowed_robot_dirs)
        elif own and not is_robot_id(own) and _robot_id(own) == robot:
            source = own  # the id of the node's own robot file
        elif robot not in known_robots():
            raise PlanError(f'robot: unknown robot {elide(robot)}; {_known(robot)}.')
        else:
            source = robot
        return load_robot(source)
    except RobotConfigError as exc:
        raise PlanError(elide(str(exc), MESSAGE_LIMIT, quote=False)) from exc


def _robot_id(source: str) -> str:
    """Return the id of the robot file ``source`` ('' when it does not load)."""
    from gait_common.robot_config import load_robot, RobotConfigError

    try:
        return load_robot(source).robot
    except RobotConfigError:
        return ''


def _allowed_robot_file(robot: str, allowed_dirs: tuple[str, ...]) -> str:
    """
    Return the real path of a robot file a request names, inside one of ``allowed_dirs``.

    :raises PlanError: For any other text (nothing is read; the message never says whether
        such a file exists).
    """
    refused = (f'robot: {elide(robot)} is not a robot id; a request names its robot by id '
               f'({_known()}); a file path is refused unless it is absolute and in a '
               "directory of the planner's parameter allowed_robot_dirs")
    dirs = [d for d in allowed_dirs if d]
    if not dirs:
        raise PlanError(f'{refused} (none allowed).')
    path = Path(robot)
    if not path.is_absolute() or path.suffix not in _ROBOT_SUFFIXES:
        raise PlanError(f'{refused} ({", ".join(dirs)}).')
    try:  # symlinks resolved: a link out of an allowed directory is refused
        real = Path(os.path.realpath(path))
        bases = [Path(os.path.realpath(d)) for d in dirs]
    except (OSError, ValueError):
        raise PlanError(f'{refused} ({", ".join(dirs)}).') from None
    if real.suffix not in _ROBOT_SUFFIXES or not any(b in real.parents for b in bases):
        raise PlanError(f'{refused} ({", ".join(dirs)}).')
    return str(real)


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
        raise PlanError(f'give a robot or a system; {_known()}.')
    if robot:
        config = _load_robot(robot, overrides)
        if system and system != config.system:
            raise PlanError(f'system: robot {config.robot!r} is a {config.system!r}, not '
                            f'{elide(system)}; give one of robot and system.')
        return Target(
            config.robot, config.system, tuple(sorted(config.parameters.items())),
            config.parameter_set, JointSpec.from_robot(config),
            overrides.default_period or config.planner.default_period,
            overrides.knot_spacing or config.planner.knot_spacing,
            overrides.max_cycles or config.planner.max_cycles)
    if system not in known_systems():
        raise PlanError(f'system: unknown system {elide(system)}; {_known(system)}.')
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
    target = resolve(robot, '', PlannerOverrides(robot=robot))  # the operator's: id or path
    model = target_model(target)
    for spec in library_specs(target.system):
        for reverse in (False, True):
            gait = spec.gait.reversed() if reverse else spec.gait
            try:
                simulate_cycle(model, gait, (spec.name, reverse, 1.0))
            except PlanError:
                continue


def list_gaits(robot: str, system: str, *, default_robot: str = '',
               overrides: PlannerOverrides | None = None) -> GaitListing:
    """
    Return the library gaits of a robot's or a system's model.

    Both empty: no gaits (the ListGaits convention: systems and robots only). ``overrides``
    (the node's parameters) replaces ``default_robot`` when given.

    :raises PlanError: On an unknown robot or system, or when the library is not available.
    """
    if not robot and not system:
        return GaitListing((), 'give a robot or a system to list its gaits')
    target = resolve(robot, system, overrides or PlannerOverrides(robot=default_robot))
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


def for_running_robot(request: PlanRequest, overrides: PlannerOverrides) -> PlanRequest:
    """
    Return an ExecuteGait goal's request, aimed at the running robot (``overrides.robot``).

    A goal executes on the robot the suite drives: it may leave robot and system empty, or
    name that robot (its id or the node's own setting) or its system.

    :raises PlanError: When the planner has no robot, or the goal names another robot or a
        system other than the running robot's.
    """
    own = overrides.robot
    elsewhere = ('a goal executes on the running robot only; start the suite for that robot '
                 '(gaitctl up ROBOT), or plan without executing (gaitctl plan, or the '
                 'PlanGait service).')
    if not own:
        raise PlanError('this planner drives no robot (its parameter robot is empty): '
                        + elsewhere)
    config = _load_robot(own, overrides)
    if request.robot and request.robot not in (own, config.robot):
        raise PlanError(f'robot: the suite runs robot {config.robot!r}, not '
                        f'{elide(request.robot)}: {elsewhere}')
    if request.system and request.system != config.system:
        raise PlanError(f'system: the running robot {config.robot!r} is a {config.system!r}, '
                        f'not {elide(request.system)}: {elsewhere}')
    return replace(request, robot=own, system='')


def _parse_goal(goal: str, coordinates: tuple[str, ...]) -> tuple[int, int]:
    match = _DIRECTION.match(goal)
    valid = ', '.join(f'{s}{c}' for c in coordinates for s in '+-')
    if not match or match.group(2) not in coordinates:
        raise PlanError(f'direction_goal: {elide(goal)} is not a direction of this system; '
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
    goal = f'{"-" if sign < 0 else "+"}{model.fiber_coordinates[axis]}'  # as parsed, bounded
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
    given = [name for name, value in (('gait', request.gait),
                                      ('expressions', request.expressions),
                                      ('direction_goal', request.direction_goal)) if value]
    if len(given) != 1:
        raise PlanError('give exactly one of gait, expressions or direction_goal (got '
                        f'{" and ".join(given) or "none"}); list the gaits with gaitctl list '
                        f'{target.robot or target.system} (or the ListGaits service).')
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
            raise PlanError(f'gait: unknown gait {elide(request.gait)} for {target.system}; '
                            f'known gaits: {", ".join(names)} (gaitctl list '
                            f'{target.robot or target.system}, or the ListGaits service).')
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
            raise PlanError(f'expressions: {elide(exc, MESSAGE_LIMIT // 2, quote=False)}') \
                from exc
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
