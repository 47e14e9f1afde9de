"""
Robot configurations: one YAML file per robot, shared by every node of the suite.

The files are gait_bringup's data (``gait_bringup/config/robots/<robot>.yaml``, installed to
``share/gait_bringup/config/robots``). This loader lives in gait_common, the light package
(no sympy) every node package depends on, so the planner, the executor and the bridges read
them through a declared dependency (a node given a file path needs no gait_bringup at all).

This module finds a robot's file (:func:`config_dirs`, :func:`robot_path`) and loads it
(:func:`load_robot`); the schema the file is checked against is
:mod:`gait_common.robot_schema` (the system, parameters, joints and planner settings) with
:mod:`gait_common.hardware_schema` (the hardware section), whose names are re-exported here.
Files are read by :mod:`gait_common.robot_file` only: bounded in size, UTF-8 text, no anchors
or aliases (so no "billion laughs"), no duplicate keys, bounded nesting and number of values.

Pure Python (no rclpy): :func:`load_robot` returns a frozen :class:`RobotConfig` or raises
:class:`RobotConfigError` with a one-line message naming the file and the key path, e.g.
``"/path/robot.yaml: joints[1].limits.velocity: must be > 0, got -1.0."`` (values are shown
elided, never in full).
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError

from gait_common.hardware_schema import HardwareConfig, PROTOCOLS
from gait_common.robot_file import parse_yaml, path_label, read_text, RobotConfigError
from gait_common.robot_schema import (
    JointConfig, JointLimits, KNOWN_SYSTEMS, MAX_MAGNITUDE, PARAMETER_RANGE, parse_robot,
    PlannerSettings, RobotConfig)
from gait_common.text import brief
from gait_common.validation import fail

__all__ = [
    'CONFIG_DIR_ENV',
    'KNOWN_PROTOCOLS',
    'KNOWN_SYSTEMS',
    'MAX_MAGNITUDE',
    'PARAMETER_RANGE',
    'HardwareConfig',
    'JointConfig',
    'JointLimits',
    'PlannerSettings',
    'RobotConfig',
    'RobotConfigError',
    'config_dirs',
    'is_robot_path',
    'list_robots',
    'load_robot',
    'parse_robot',
    'robot_path',
]

#: Environment variable naming extra directories (``os.pathsep``-separated) searched first.
CONFIG_DIR_ENV = 'GAIT_ROBOT_CONFIG_PATH'

#: The protocols a robot file may name (``hardware_schema.PROTOCOLS``; ``mock`` = the twin).
KNOWN_PROTOCOLS: tuple[str, ...] = PROTOCOLS

_PARSED: dict[tuple[str, str], RobotConfig] = {}


def config_dirs() -> list[Path]:
    """
    Return the directories searched for robot files, in order.

    The directories of ``$GAIT_ROBOT_CONFIG_PATH`` come first, then gait_bringup's installed
    share directory (``config/robots`` of ``get_package_share_directory('gait_bringup')``,
    found through the ament index of ``$AMENT_PREFIX_PATH``; none when gait_bringup is not
    installed). The list is worked out once per value of the two variables (the planner
    resolves a robot id on every request).
    """
    return list(_config_dirs(os.environ.get(CONFIG_DIR_ENV, ''),
                             os.environ.get('AMENT_PREFIX_PATH', '')))


@functools.lru_cache(maxsize=8)
def _config_dirs(extra: str, prefixes: str) -> tuple[Path, ...]:
    dirs: list[Path] = [Path(entry) for entry in extra.split(os.pathsep) if entry]
    try:
        share = get_package_share_directory('gait_bringup')
    except (PackageNotFoundError, OSError):  # not installed, or no AMENT_PREFIX_PATH
        pass
    else:
        dirs.append(Path(share) / 'config' / 'robots')
    return tuple(dict.fromkeys(dirs))


def list_robots() -> list[str]:
    """Return the sorted ids of every robot file found in :func:`config_dirs`."""
    ids: set[str] = set()
    for d in config_dirs():
        if d.is_dir():
            ids.update(p.stem for p in d.glob('*.yaml'))
    return sorted(ids)


def is_robot_path(robot_id_or_path: str | os.PathLike[str]) -> bool:
    """Return True when a robot argument is a file path (ends in .yaml/.yml or has a /)."""
    text = str(robot_id_or_path)
    return text.endswith(('.yaml', '.yml')) or os.sep in text


def robot_path(robot_id: str) -> Path:
    """
    Return the file of a robot id.

    :raises RobotConfigError: When no directory holds ``<robot_id>.yaml`` (lists the known).
    """
    if not robot_id or '/' in robot_id or robot_id.startswith('.'):
        raise RobotConfigError(f'robot: not a robot id: {brief(robot_id)}.')
    for d in config_dirs():
        candidate = d / f'{robot_id}.yaml'
        if candidate.is_file():
            return candidate
    raise RobotConfigError(
        f'robot: unknown robot {brief(robot_id)}; known robots: {", ".join(list_robots())}.')


def load_robot(robot_id_or_path: str | os.PathLike[str]) -> RobotConfig:
    """
    Load and validate a robot configuration by id or by file path.

    :param robot_id_or_path: A robot id (file stem in :func:`config_dirs`) or a path to a file.
    :returns: The validated configuration.
    :raises RobotConfigError: On a missing, oversized or unreadable file, bad YAML or any
        schema violation; the one-line message starts with the file.
    """
    text = str(robot_id_or_path)
    if is_robot_path(text):
        path = Path(text)
        if not path.is_file():
            raise RobotConfigError(f'robot: no such file: {brief(text, 200)}.')
    else:
        path = robot_path(text)
    text = read_text(path)
    key = (str(path), text)  # keyed by content: an edited file is parsed again
    cached = _PARSED.get(key)
    if cached is not None:
        return cached
    data = parse_yaml(text, path)
    try:
        config = parse_robot(data, path=path)
        if config.robot != path.stem:
            raise fail('robot', f'must equal the file stem {brief(path.stem)}, got '
                       f'{brief(config.robot)}')
    except RobotConfigError as exc:
        raise RobotConfigError(f'{path_label(path)}: {exc}') from None
    if len(_PARSED) > 64:
        _PARSED.clear()
    _PARSED[key] = config
    return config
