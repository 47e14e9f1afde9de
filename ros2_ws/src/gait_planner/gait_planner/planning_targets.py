"""
What a request plans for: its robot file or bare system, resolved to a :class:`Target`.

No ROS and no caches. A request names a robot (a robot file, by id) or a bare system;
:func:`resolve` gives the system, its model inputs, joints and planner settings. A request
never names a file unless the node allows its directory (:class:`PlannerOverrides`); an
ExecuteGait goal runs on the node's own robot only (:func:`for_running_robot`).
"""

from __future__ import annotations

from dataclasses import replace
import difflib
import os
from pathlib import Path
import re

from gait_common.robot_config import list_robots, load_robot, RobotConfig, RobotConfigError
from gait_mechanics.catalog import SYSTEM_IDS
from gait_mechanics.errors import ModelError
from gait_mechanics.registry import is_file_reference, list_systems, resolve_system

from gait_planner.planning_approach import JointSpec
from gait_planner.planning_records import (elide, MESSAGE_LIMIT, PlanError, PlannerOverrides,
                                           PlanRequest, Target)

__all__ = ['for_running_robot', 'is_robot_id', 'known_robots', 'known_systems', 'load_config',
           'resolve']

#: Settings of a bare system (no robot file): the schema's defaults.
_BARE_PERIOD, _BARE_SPACING, _BARE_MAX_CYCLES = 4.0, 0.02, 50
#: A robot id as a request gives it: a robot file's stem, never a path.
_ROBOT_ID = re.compile(r'[A-Za-z0-9_][A-Za-z0-9_.-]{0,99}')
_ROBOT_SUFFIXES = ('.yaml', '.yml')
#: Where a user finds the known robots, systems and gaits (the CLI and the service).
_LIST_HINT = 'gaitctl list, or the ListGaits service'


def known_systems() -> tuple[str, ...]:
    """Return the system ids: the built-ins, then the description files on GAIT_SYSTEM_PATH."""
    return (*SYSTEM_IDS, *(s.id for s in list_systems(errors=[]) if not s.builtin))


def known_robots() -> tuple[str, ...]:
    """Return the robot configuration ids (none found when gait_bringup is not installed)."""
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


def load_config(robot: str, overrides: PlannerOverrides) -> RobotConfig:
    """
    Return the RobotConfig a request's robot field names.

    The node's own ``robot`` (an id or a path the operator set) and robot ids load; any other
    text is a path, refused before anything is read unless it lies in an allowed directory.

    :raises PlanError: On an unknown robot, a refused path or an invalid robot file.
    """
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
    return _allowed_file(robot, allowed_dirs, refused)


def _allowed_file(text: str, allowed_dirs: tuple[str, ...], refused: str) -> str:
    """
    Return the real path of a YAML file a request names, inside one of ``allowed_dirs``.

    The one rule for every file a request may name (a robot file, a system description
    file): absolute, ``.yaml``/``.yml``, and, symlinks resolved, inside an allowed directory.

    :raises PlanError: ``refused`` (plus the allowed directories) for any other text; nothing
        is read and the message never says whether such a file exists.
    """
    dirs = [d for d in allowed_dirs if d]
    if not dirs:
        raise PlanError(f'{refused} (none allowed).')
    path = Path(text)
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


def _bare_system(system: str, overrides: PlannerOverrides) -> str:
    """
    Return the model reference of a request's bare ``system``.

    That is a built-in id, or the file of a user's system: the node's robot's system, an id
    on GAIT_SYSTEM_PATH, or a description file in an allowed directory.

    :raises PlanError: On an unknown id, or a file path outside the allowed directories
        (refused before anything is read).
    """
    if system in SYSTEM_IDS:
        return system
    if overrides.robot:  # the running robot's own system, by its id
        try:
            config = load_config(overrides.robot, overrides)
        except PlanError:
            pass
        else:
            if system in (config.system_id, config.system):
                return config.system
    if is_file_reference(system) or '\x00' in system:
        system = _allowed_file(
            system, overrides.allowed_robot_dirs,
            f'system: {elide(system)} is not a system id; a request names its system by id '
            f'({_known()}); a description file is refused unless it is absolute and in a '
            "directory of the planner's parameter allowed_robot_dirs")
    try:
        source = resolve_system(system)
    except ModelError as exc:
        if is_file_reference(system) or not str(exc).startswith('unknown system'):
            raise PlanError(f'system: {elide(str(exc), MESSAGE_LIMIT // 2, quote=False)}') \
                from exc
        raise PlanError(f'system: unknown system {elide(system)}; {_known(system)}.') from exc
    return source.id if source.builtin else str(source.path)


def resolve(robot: str, system: str, overrides: PlannerOverrides) -> Target:
    """
    Return the target of a request (robot file, bare system, or the node's robot).

    :raises PlanError: When neither is given (and the node has no robot), on an unknown robot
        or system, or a system that is not the robot's.
    """
    if not robot and not system:
        robot = overrides.robot
    if not robot and not system:
        raise PlanError(f'give a robot or a system; {_known()}.')
    if robot:
        config = load_config(robot, overrides)
        if system and system not in (config.system, config.system_id):
            raise PlanError(f'system: robot {config.robot!r} is a {config.system_id!r}, not '
                            f'{elide(system)}; give one of robot and system.')
        return Target(
            config.robot, config.system, tuple(sorted(config.parameters.items())),
            config.parameter_set, JointSpec.from_robot(config),
            overrides.default_period or config.planner.default_period,
            overrides.knot_spacing or config.planner.knot_spacing,
            overrides.max_cycles or config.planner.max_cycles)
    return Target('', _bare_system(system, overrides), (), None, None,
                  overrides.default_period or _BARE_PERIOD,
                  overrides.knot_spacing or _BARE_SPACING,
                  overrides.max_cycles or _BARE_MAX_CYCLES)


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
    config = load_config(own, overrides)
    if request.robot and request.robot not in (own, config.robot):
        raise PlanError(f'robot: the suite runs robot {config.robot!r}, not '
                        f'{elide(request.robot)}: {elsewhere}')
    if request.system and request.system not in (config.system, config.system_id):
        raise PlanError(f'system: the running robot {config.robot!r} is a {config.system_id!r}, '
                        f'not {elide(request.system)}: {elsewhere}')
    return replace(request, robot=own, system='')
