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

The file is checked against its system before anything uses it: each joint names one of the
system's base variables (the joints are kept in the system's base-variable order, whatever
their order in the file), every base variable has its joint, ``parameter_set`` is one of the
system's sets, the ``parameters`` are the system's, and every number is finite and within a
sane range (:data:`PARAMETER_RANGE` for the physical parameters, :data:`MAX_MAGNITUDE` for
joint values).

Files are read by :func:`gait_common.robot_file.read_yaml` only: bounded in size, UTF-8
text, no anchors or aliases (so no "billion laughs"), no duplicate keys, bounded nesting and
number of values.

Pure Python (no rclpy): :func:`load_robot` returns a frozen :class:`RobotConfig` or raises
:class:`RobotConfigError` with a one-line message naming the file and the key path, e.g.
``"/path/robot.yaml: joints[1].limits.velocity: must be > 0, got -1.0."`` (values are shown
elided, never in full).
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

from gait_common.robot_file import parse_yaml, path_label, read_text, RobotConfigError
from gait_common.text import brief
from gait_mechanics.catalog import SYSTEM_IDS

__all__ = [
    'CONFIG_DIR_ENV',
    'KNOWN_PROTOCOLS',
    'KNOWN_SYSTEMS',
    'MAX_MAGNITUDE',
    'PARAMETER_RANGE',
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

#: Serial protocols the bridge speaks (``mock`` = the digital twin, no hardware).
KNOWN_PROTOCOLS: tuple[str, ...] = ('maestro', 'ssc32', 'roboclaw', 'mock')

#: The mechanics-core catalog's system ids (one source of truth: ``catalog.SYSTEM_IDS``; the
#: catalog registry imports no sympy). :func:`parse_robot` checks a file against the system's
#: description (base variables, parameters, parameter sets).
KNOWN_SYSTEMS: tuple[str, ...] = SYSTEM_IDS

#: Range of a physical parameter (SI units: m, kg, kg m^2) that must be > 0; one that may be
#: zero (a point mass) ranges from 0 to the same maximum. Outside it the twin's mechanics
#: overflow or turn singular (1e200 overflows when the model is instantiated).
PARAMETER_RANGE: tuple[float, float] = (1e-3, 1e3)
#: Largest magnitude of any other number of a robot file (joint limits, offsets, scales).
MAX_MAGNITUDE = 1e6

_PARSED: dict[tuple[str, str], RobotConfig] = {}
_TOP_KEYS = frozenset({'robot', 'description', 'system', 'parameter_set', 'parameters',
                       'joints', 'planner', 'hardware'})
_JOINT_KEYS = frozenset({'name', 'base_variable', 'scale', 'offset', 'direction', 'limits'})
_LIMIT_KEYS = frozenset({'position', 'velocity', 'acceleration'})
_PLANNER_KEYS = frozenset({'default_period', 'knot_spacing', 'max_cycles'})
#: Units of parameters that cannot be negative (lengths, masses, inertias).
_NONNEGATIVE_UNITS = frozenset({'m', 'kg', 'kg m^2'})
#: The planner node's own bounds of its knot_spacing and max_cycles parameters.
_MAX_KNOT_SPACING = 1.0
_MAX_CYCLES = 100_000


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
            raise _fail('robot', f'must equal the file stem {brief(path.stem)}, got '
                        f'{brief(config.robot)}')
    except RobotConfigError as exc:
        raise RobotConfigError(f'{path_label(path)}: {exc}') from None
    if len(_PARSED) > 64:
        _PARSED.clear()
    _PARSED[key] = config
    return config


# --- schema validation -----------------------------------------------------------------------


def _fail(key: str, message: str) -> RobotConfigError:
    return RobotConfigError(f'{key}: {message}.')


def _mapping(value: Any, key: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise _fail(key, f'must be a mapping, got {type(value).__name__} {brief(value)}')
    return value


def _key_label(key: Any) -> str:
    """Return a mapping key for a key path: plain when a short identifier, else a brief repr."""
    plain = isinstance(key, str) and key.isidentifier() and len(key) <= 40
    return key if plain else brief(key, 40)


def _unknown(mapping: Mapping[str, Any], allowed: frozenset[str], key: str) -> None:
    extra = sorted(_key_label(k) for k in mapping if k not in allowed)
    if extra:
        more = f' and {len(extra) - 3} more' if len(extra) > 3 else ''
        raise _fail(key, f'unknown key(s) {", ".join(extra[:3])}{more}; allowed: '
                    f'{", ".join(sorted(allowed))}')


def _string(value: Any, key: str, *, allow_empty: bool = False) -> str:
    if not isinstance(value, str) or (not allow_empty and not value.strip()):
        raise _fail(key, f'must be a non-empty string, got {brief(value)}')
    return value


def _number(value: Any, key: str, *, positive: bool = False,
            bound: float = MAX_MAGNITUDE) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _fail(key, f'must be a number, got {brief(value)}')
    try:
        out = float(value)
    except OverflowError:
        out = math.inf
    if not math.isfinite(out):
        raise _fail(key, f'must be finite, got {brief(value)}')
    if positive and out <= 0.0:
        raise _fail(key, f'must be > 0, got {out!r}')
    if abs(out) > bound:
        raise _fail(key, f'must be at most {bound:g} in magnitude, got {out:g}')
    return out


def _limits(value: Any, key: str) -> JointLimits:
    limits = _mapping(value, key)
    _unknown(limits, _LIMIT_KEYS, key)
    for name in sorted(_LIMIT_KEYS):
        if name not in limits:
            raise _fail(f'{key}.{name}', 'missing')
    position = limits['position']
    if not isinstance(position, Sequence) or isinstance(position, str) or len(position) != 2:
        raise _fail(f'{key}.position', f'must be a pair [min, max], got {brief(position)}')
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
    if isinstance(direction, bool) or not isinstance(direction, int) or \
            direction not in (1, -1):
        raise _fail(f'{key}.direction', f'must be 1 or -1, got {brief(direction)}')
    scale = _number(joint.get('scale', 1.0), f'{key}.scale', positive=True)
    if scale < 1.0 / MAX_MAGNITUDE:
        raise _fail(f'{key}.scale', f'must be at least {1.0 / MAX_MAGNITUDE:g}, got {scale:g}')
    return JointConfig(
        name=_string(joint['name'], f'{key}.name'),
        base_variable=_string(joint['base_variable'], f'{key}.base_variable'),
        scale=scale,
        offset=_number(joint.get('offset', 0.0), f'{key}.offset'),
        direction=int(direction),
        limits=_limits(joint['limits'], f'{key}.limits'))


def _planner(value: Any) -> PlannerSettings:
    if value is None:
        return PlannerSettings()
    from gait_mechanics.timing import MAX_PERIOD, MIN_PERIOD  # the gaits' own bounds

    planner = _mapping(value, 'planner')
    _unknown(planner, _PLANNER_KEYS, 'planner')
    defaults = PlannerSettings()
    max_cycles = planner.get('max_cycles', defaults.max_cycles)
    if isinstance(max_cycles, bool) or not isinstance(max_cycles, int) or \
            not 1 <= max_cycles <= _MAX_CYCLES:
        raise _fail('planner.max_cycles', f'must be an integer >= 1 and <= {_MAX_CYCLES}, '
                    f'got {brief(max_cycles)}')
    period = _number(planner.get('default_period', defaults.default_period),
                     'planner.default_period', positive=True)
    if not MIN_PERIOD <= period <= MAX_PERIOD:
        raise _fail('planner.default_period', f'must be in [{MIN_PERIOD:g}, {MAX_PERIOD:g}] '
                    f'seconds, got {period:g}')
    spacing = _number(planner.get('knot_spacing', defaults.knot_spacing),
                      'planner.knot_spacing', positive=True)
    if spacing > _MAX_KNOT_SPACING:
        raise _fail('planner.knot_spacing', f'must be at most {_MAX_KNOT_SPACING:g} s, got '
                    f'{spacing:g}')
    return PlannerSettings(default_period=period, knot_spacing=spacing, max_cycles=max_cycles)


def _description(system: str) -> Any:
    """Return a system's base variables and parameters (what the file is checked against)."""
    from gait_mechanics.errors import ModelError
    from gait_mechanics.model import system_facts  # the compiled metadata: no sympy

    try:
        return system_facts(system)
    except ModelError as exc:
        raise _fail('system', str(exc).rstrip('.')) from None


def _parameter_set(value: Any, description: Any) -> str | None:
    name = _string(value, 'parameter_set')
    if name == 'default':
        return None
    if name not in description.parameter_sets:
        known = ', '.join(['default', *description.parameter_sets])
        raise _fail('parameter_set', f'unknown parameter set {brief(name)} of '
                    f'{description.id}; known: {known}')
    return name


def _parameters(value: Any, description: Any) -> dict[str, float]:
    raw = _mapping(value if value is not None else {}, 'parameters')
    known = {p.name: p for p in description.parameters}
    low_positive, high = PARAMETER_RANGE
    out: dict[str, float] = {}
    for name, item in raw.items():
        key = f'parameters.{_key_label(name)}'
        if name not in known:
            raise _fail(key, f'not a parameter of {description.id}; its parameters: '
                        f'{", ".join(known)}')
        param = known[name]
        number = _number(item, key)
        if param.positive:
            low = low_positive
        else:
            low = 0.0 if param.unit in _NONNEGATIVE_UNITS else -high
        if not low <= number <= high:
            unit = f' {param.unit}' if param.unit else ''
            raise _fail(key, f'must be in [{low:g}, {high:g}]{unit}, got {number:g}')
        out[name] = number
    return out


def _base_order(joints: tuple[JointConfig, ...], description: Any) -> tuple[JointConfig, ...]:
    """Return the joints in the system's base-variable order (one joint per base variable)."""
    base = tuple(description.base_names)
    for i, joint in enumerate(joints):
        if joint.base_variable not in base:
            raise _fail(f'joints[{i}].base_variable',
                        f'{brief(joint.base_variable)} is not a base variable of '
                        f'{description.id}; its base variables: {", ".join(base)}')
    named = {j.base_variable for j in joints}
    missing = [b for b in base if b not in named]
    if missing:
        raise _fail('joints', f'{description.id} has {len(base)} base variable(s) '
                    f'({", ".join(base)}), one joint each; no joint drives '
                    f'{", ".join(missing)}')
    return tuple(sorted(joints, key=lambda j: base.index(j.base_variable)))


def parse_robot(data: Any, *, path: Path | None = None) -> RobotConfig:
    """
    Validate a robot configuration mapping (already parsed YAML) and return it as a record.

    The joints are checked against the system's base variables and kept in their order
    (``joints[i].base_variable`` says which base variable a joint drives); the parameters
    and the parameter set against the system's.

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
        raise _fail('system', f'unknown system {brief(system)}; known systems: '
                    f'{", ".join(KNOWN_SYSTEMS)}')
    joints_value = top['joints']
    if not isinstance(joints_value, Sequence) or isinstance(joints_value, str) or \
            not joints_value:
        raise _fail('joints', f'must be a non-empty list, got {brief(joints_value)}')
    joints = tuple(_joint(j, f'joints[{i}]') for i, j in enumerate(joints_value))
    for attr in ('name', 'base_variable'):
        seen: set[str] = set()
        for i, j in enumerate(joints):
            value = getattr(j, attr)
            if value in seen:
                raise _fail(f'joints[{i}].{attr}', f'duplicate {brief(value)}')
            seen.add(value)
    hardware = _mapping(top['hardware'], 'hardware')
    protocol = _string(hardware.get('protocol'), 'hardware.protocol')
    if protocol not in KNOWN_PROTOCOLS:
        raise _fail('hardware.protocol', f'unknown protocol {brief(protocol)}; known: '
                    f'{", ".join(KNOWN_PROTOCOLS)}')
    calibrated = hardware.get('calibrated', protocol == 'mock')
    if not isinstance(calibrated, bool):
        raise _fail('hardware.calibrated', f'must be true or false, got {brief(calibrated)}')
    description = _string(top.get('description', ''), 'description', allow_empty=True)
    planner = _planner(top.get('planner'))
    system_description = _description(system)
    return RobotConfig(
        robot=robot,
        description=description,
        system=system,
        parameter_set=_parameter_set(top.get('parameter_set', 'default'), system_description),
        parameters=_parameters(top.get('parameters'), system_description),
        joints=_base_order(joints, system_description),
        planner=planner,
        hardware=dict(hardware),
        protocol=protocol,
        calibrated=calibrated,
        path=path)
