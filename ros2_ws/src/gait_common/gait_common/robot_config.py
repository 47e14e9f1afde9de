"""
Robot configurations: one YAML file per robot, shared by every node of the suite.

The files are gait_bringup's data (``gait_bringup/config/robots/<robot>.yaml``, installed to
``share/gait_bringup/config/robots``). This loader lives in gait_common, the light package
(no sympy) every node package depends on, so the planner, the executor and the bridges read
them through a declared dependency (a node given a file path needs no gait_bringup at all).

A file names the mechanics-core system the robot is a model of (and its parameter set and
overrides), the joints (one per base variable, with the map ``joint = offset + direction *
scale * base_variable`` and position, velocity and acceleration limits), optional planner
settings, and a ``hardware`` section for the serial bridge. The hardware section is kept here
as a raw mapping plus its ``protocol``; its details are parsed by
``servo_bridge.hardware_config.parse_hardware``.

Pure Python (no rclpy): :func:`load_robot` returns a frozen :class:`RobotConfig` or raises
:class:`RobotConfigError` with a message naming the key path, e.g.
``"joints[1].limits.velocity: must be > 0, got -1.0."``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
import functools
import math
import os
from pathlib import Path
from typing import Any

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
import yaml

from gait_mechanics.catalog import SYSTEM_IDS

__all__ = [
    'CONFIG_DIR_ENV',
    'KNOWN_PROTOCOLS',
    'KNOWN_SYSTEMS',
    'JointConfig',
    'JointLimits',
    'PlannerSettings',
    'RobotConfig',
    'RobotConfigError',
    'config_dirs',
    'list_robots',
    'load_robot',
    'parse_robot',
    'robot_path',
]

#: Environment variable naming extra directories (``os.pathsep``-separated) searched first.
CONFIG_DIR_ENV = 'GAIT_ROBOT_CONFIG_PATH'

#: Serial protocols the bridge speaks (``mock`` = the digital twin, no hardware).
KNOWN_PROTOCOLS: tuple[str, ...] = ('maestro', 'ssc32', 'roboclaw', 'mock')

#: The mechanics-core catalog's system ids (one source of truth: ``catalog.SYSTEM_IDS``; the
#: catalog registry imports no sympy). The planner checks the base variables against the
#: core's description when it loads the model.
KNOWN_SYSTEMS: tuple[str, ...] = SYSTEM_IDS

_PARSED: dict[tuple[str, str], RobotConfig] = {}
_TOP_KEYS = frozenset({'robot', 'description', 'system', 'parameter_set', 'parameters',
                       'joints', 'planner', 'hardware'})
_JOINT_KEYS = frozenset({'name', 'base_variable', 'scale', 'offset', 'direction', 'limits'})
_LIMIT_KEYS = frozenset({'position', 'velocity', 'acceleration'})
_PLANNER_KEYS = frozenset({'default_period', 'knot_spacing', 'max_cycles'})


class RobotConfigError(ValueError):
    """A robot configuration file is missing, unreadable or violates the schema."""


@dataclass(frozen=True)
class JointLimits:
    """Limits of one joint, in joint units (rad, rad/s, rad/s^2)."""

    position_min: float
    position_max: float
    velocity: float
    acceleration: float


@dataclass(frozen=True)
class JointConfig:
    """One actuated joint: ``joint = offset + direction * scale * base_variable``."""

    name: str
    base_variable: str
    scale: float
    offset: float
    direction: int
    limits: JointLimits

    @property
    def gain(self) -> float:
        """Return ``direction * scale``, the derivative of the joint by its base variable."""
        return float(self.direction) * self.scale

    def to_joint(self, base_value: float) -> float:
        """Return the joint position for a base-variable value."""
        return self.offset + self.gain * base_value

    def to_base(self, joint_value: float) -> float:
        """Return the base-variable value for a joint position."""
        return (joint_value - self.offset) / self.gain


@dataclass(frozen=True)
class PlannerSettings:
    """Planner defaults of a robot: seconds per cycle, knot spacing (s), cycle cap."""

    default_period: float = 4.0
    knot_spacing: float = 0.02
    max_cycles: int = 50


@dataclass(frozen=True)
class RobotConfig:
    """A validated robot configuration (see the module docstring for the schema)."""

    robot: str
    description: str
    system: str
    parameter_set: str | None
    parameters: Mapping[str, float]
    joints: tuple[JointConfig, ...]
    planner: PlannerSettings
    hardware: Mapping[str, Any]
    protocol: str
    calibrated: bool
    path: Path | None = field(default=None, compare=False)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Return the joint names in base-variable order."""
        return tuple(j.name for j in self.joints)

    @property
    def base_variables(self) -> tuple[str, ...]:
        """Return the base-variable names in the order of the joints."""
        return tuple(j.base_variable for j in self.joints)

    @property
    def is_mock(self) -> bool:
        """Return True for a simulated robot (hardware protocol ``mock``)."""
        return self.protocol == 'mock'

    def to_joints(self, base: Sequence[float]) -> list[float]:
        """Map base-variable values (base order) to joint positions."""
        return [j.to_joint(float(b)) for j, b in zip(self.joints, base, strict=True)]

    def to_base(self, joints: Sequence[float]) -> list[float]:
        """Map joint positions (joint order) to base-variable values."""
        return [j.to_base(float(q)) for j, q in zip(self.joints, joints, strict=True)]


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


def robot_path(robot_id: str) -> Path:
    """
    Return the file of a robot id.

    :raises RobotConfigError: When no directory holds ``<robot_id>.yaml`` (lists the known).
    """
    if not robot_id or '/' in robot_id or robot_id.startswith('.'):
        raise RobotConfigError(f'robot: not a robot id: {robot_id!r}.')
    for d in config_dirs():
        candidate = d / f'{robot_id}.yaml'
        if candidate.is_file():
            return candidate
    raise RobotConfigError(
        f'robot: unknown robot {robot_id!r}; known robots: {", ".join(list_robots())}.')


def load_robot(robot_id_or_path: str | os.PathLike[str]) -> RobotConfig:
    """
    Load and validate a robot configuration by id or by file path.

    :param robot_id_or_path: A robot id (file stem in :func:`config_dirs`) or a path to a file.
    :returns: The validated configuration.
    :raises RobotConfigError: On a missing file, bad YAML or any schema violation.
    """
    text = str(robot_id_or_path)
    if text.endswith(('.yaml', '.yml')) or os.sep in text:
        path = Path(text)
        if not path.is_file():
            raise RobotConfigError(f'robot: no such file: {text!r}.')
    else:
        path = robot_path(text)
    try:
        text = path.read_text()
    except OSError as exc:
        raise RobotConfigError(f'{path}: cannot read: {exc}') from exc
    key = (str(path), text)  # keyed by content: an edited file is parsed again
    cached = _PARSED.get(key)
    if cached is not None:
        return cached
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise RobotConfigError(f'{path}: not valid YAML: {exc}') from exc
    config = parse_robot(data, path=path)
    if config.robot != path.stem:
        raise RobotConfigError(
            f'robot: must equal the file stem {path.stem!r}, got {config.robot!r}.')
    if len(_PARSED) > 64:
        _PARSED.clear()
    _PARSED[key] = config
    return config


# --- schema validation -----------------------------------------------------------------------


def _fail(key: str, message: str) -> RobotConfigError:
    return RobotConfigError(f'{key}: {message}.')


def _mapping(value: Any, key: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise _fail(key, f'must be a mapping, got {type(value).__name__} {value!r}')
    return value


def _unknown(mapping: Mapping[str, Any], allowed: frozenset[str], key: str) -> None:
    extra = sorted(str(k) for k in mapping if k not in allowed)
    if extra:
        raise _fail(key, f'unknown key(s) {", ".join(extra)}; allowed: '
                    f'{", ".join(sorted(allowed))}')


def _string(value: Any, key: str, *, allow_empty: bool = False) -> str:
    if not isinstance(value, str) or (not allow_empty and not value.strip()):
        raise _fail(key, f'must be a non-empty string, got {value!r}')
    return value


def _number(value: Any, key: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _fail(key, f'must be a number, got {value!r}')
    out = float(value)
    if not math.isfinite(out):
        raise _fail(key, f'must be finite, got {value!r}')
    if positive and out <= 0.0:
        raise _fail(key, f'must be > 0, got {out!r}')
    return out


def _limits(value: Any, key: str) -> JointLimits:
    limits = _mapping(value, key)
    _unknown(limits, _LIMIT_KEYS, key)
    for name in sorted(_LIMIT_KEYS):
        if name not in limits:
            raise _fail(f'{key}.{name}', 'missing')
    position = limits['position']
    if not isinstance(position, Sequence) or isinstance(position, str) or len(position) != 2:
        raise _fail(f'{key}.position', f'must be a pair [min, max], got {position!r}')
    low = _number(position[0], f'{key}.position[0]')
    high = _number(position[1], f'{key}.position[1]')
    if not low < high:
        raise _fail(f'{key}.position', f'min must be < max, got [{low!r}, {high!r}]')
    return JointLimits(low, high, _number(limits['velocity'], f'{key}.velocity', positive=True),
                       _number(limits['acceleration'], f'{key}.acceleration', positive=True))


def _joint(value: Any, key: str) -> JointConfig:
    joint = _mapping(value, key)
    _unknown(joint, _JOINT_KEYS, key)
    for name in ('name', 'base_variable', 'limits'):
        if name not in joint:
            raise _fail(f'{key}.{name}', 'missing')
    direction = joint.get('direction', 1)
    if isinstance(direction, bool) or direction not in (1, -1):
        raise _fail(f'{key}.direction', f'must be 1 or -1, got {direction!r}')
    return JointConfig(
        name=_string(joint['name'], f'{key}.name'),
        base_variable=_string(joint['base_variable'], f'{key}.base_variable'),
        scale=_number(joint.get('scale', 1.0), f'{key}.scale', positive=True),
        offset=_number(joint.get('offset', 0.0), f'{key}.offset'),
        direction=int(direction),
        limits=_limits(joint['limits'], f'{key}.limits'))


def _planner(value: Any) -> PlannerSettings:
    if value is None:
        return PlannerSettings()
    planner = _mapping(value, 'planner')
    _unknown(planner, _PLANNER_KEYS, 'planner')
    defaults = PlannerSettings()
    max_cycles = planner.get('max_cycles', defaults.max_cycles)
    if isinstance(max_cycles, bool) or not isinstance(max_cycles, int) or max_cycles < 1:
        raise _fail('planner.max_cycles', f'must be an integer >= 1, got {max_cycles!r}')
    return PlannerSettings(
        default_period=_number(planner.get('default_period', defaults.default_period),
                               'planner.default_period', positive=True),
        knot_spacing=_number(planner.get('knot_spacing', defaults.knot_spacing),
                             'planner.knot_spacing', positive=True),
        max_cycles=max_cycles)


def parse_robot(data: Any, *, path: Path | None = None) -> RobotConfig:
    """
    Validate a robot configuration mapping (already parsed YAML) and return it as a record.

    :param data: The mapping (see the module docstring for the schema).
    :param path: The file it came from, kept for messages and tools.
    :raises RobotConfigError: On the first schema violation, naming the key path.
    """
    top = _mapping(data, 'robot configuration')
    _unknown(top, _TOP_KEYS, 'robot configuration')
    for name in ('robot', 'system', 'joints', 'hardware'):
        if name not in top:
            raise _fail(name, 'missing')
    robot = _string(top['robot'], 'robot')
    system = _string(top['system'], 'system')
    if system not in KNOWN_SYSTEMS:
        raise _fail('system', f'unknown system {system!r}; known systems: '
                    f'{", ".join(KNOWN_SYSTEMS)}')
    parameter_set: str | None = top.get('parameter_set', 'default')
    parameter_set = _string(parameter_set, 'parameter_set')
    raw_params = _mapping(top.get('parameters') or {}, 'parameters')
    parameters = {str(k): _number(v, f'parameters.{k}') for k, v in raw_params.items()}
    joints_value = top['joints']
    if not isinstance(joints_value, Sequence) or isinstance(joints_value, str) or \
            not joints_value:
        raise _fail('joints', f'must be a non-empty list, got {joints_value!r}')
    joints = tuple(_joint(j, f'joints[{i}]') for i, j in enumerate(joints_value))
    for attr in ('name', 'base_variable'):
        seen: set[str] = set()
        for i, j in enumerate(joints):
            value = getattr(j, attr)
            if value in seen:
                raise _fail(f'joints[{i}].{attr}', f'duplicate {value!r}')
            seen.add(value)
    hardware = _mapping(top['hardware'], 'hardware')
    protocol = _string(hardware.get('protocol'), 'hardware.protocol')
    if protocol not in KNOWN_PROTOCOLS:
        raise _fail('hardware.protocol', f'unknown protocol {protocol!r}; known: '
                    f'{", ".join(KNOWN_PROTOCOLS)}')
    calibrated = hardware.get('calibrated', protocol == 'mock')
    if not isinstance(calibrated, bool):
        raise _fail('hardware.calibrated', f'must be true or false, got {calibrated!r}')
    return RobotConfig(
        robot=robot,
        description=_string(top.get('description', ''), 'description', allow_empty=True),
        system=system,
        parameter_set=None if parameter_set == 'default' else parameter_set,
        parameters=parameters,
        joints=joints,
        planner=_planner(top.get('planner')),
        hardware=dict(hardware),
        protocol=protocol,
        calibrated=calibrated,
        path=path)
