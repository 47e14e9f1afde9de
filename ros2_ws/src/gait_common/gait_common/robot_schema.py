"""
The robot-file schema: what a robot file holds, checked against its system.

A file names the mechanics-core system the robot is a model of (and its parameter set and
overrides), the joints (one per base variable, with the map ``joint = offset + direction *
scale * base_variable`` and position, velocity and acceleration limits), optional planner
settings, the ``hardware`` section (:mod:`gait_common.hardware_schema`: the protocol, and
for a serial controller its port, channels or motors) and the optional ``twin`` section
(:mod:`gait_common.twin_schema`: the mock bridge's twin, reduced or MuJoCo, and its physics).

The file is checked against its system before anything uses it: each joint names one of the
system's base variables (the joints are kept in the system's base-variable order, whatever
their order in the file), every base variable has its joint, ``parameter_set`` is one of the
system's sets, the ``parameters`` are the system's, every number is finite and within a sane
range (:data:`PARAMETER_RANGE` for the physical parameters, :data:`MAX_MAGNITUDE` for joint
values, the hardware's own bound for hardware numbers), and the hardware section drives each
joint once. One set of helpers checks every section (:mod:`gait_common.validation`).

:func:`parse_robot` returns a frozen :class:`RobotConfig` or raises
:class:`~gait_common.robot_file.RobotConfigError` with a one-line message naming the key
path, e.g. ``"joints[1].limits.velocity: must be > 0, got -1.0."`` (values are shown elided,
never in full); :func:`gait_common.robot_config.load_robot` puts the file in front.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
import os
from pathlib import Path
from typing import Any

from gait_common.hardware_schema import HardwareConfig, parse_hardware
from gait_common.text import brief, elide
from gait_common.twin_schema import parse_twin, TwinSettings
from gait_common.validation import check_number, fail, key_label, Section
from gait_mechanics.catalog import SYSTEM_IDS

__all__ = [
    'KNOWN_SYSTEMS',
    'MAX_MAGNITUDE',
    'PARAMETER_RANGE',
    'JointConfig',
    'JointLimits',
    'PlannerSettings',
    'RobotConfig',
    'parse_robot',
]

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

_TOP_KEYS = frozenset({'robot', 'description', 'system', 'parameter_set', 'parameters',
                       'joints', 'planner', 'hardware', 'twin'})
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
    #: What the model loaders take (:func:`gait_mechanics.registry.load_system`): a built-in
    #: id, or the absolute path of a user's description file (named by id or path).
    system: str
    parameter_set: str | None
    parameters: Mapping[str, float]
    joints: tuple[JointConfig, ...]
    planner: PlannerSettings
    hardware: HardwareConfig
    twin: TwinSettings = field(default_factory=TwinSettings)
    path: Path | None = field(default=None, compare=False)
    #: The system's id (the same as ``system`` for a built-in).
    system_id: str = ''

    @property
    def protocol(self) -> str:
        """Return the hardware's protocol; ``mock`` is the digital twin."""
        return self.hardware.protocol

    @property
    def calibrated(self) -> bool:
        """Return True when the hardware section is marked as calibrated."""
        return self.hardware.calibrated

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
        return self.hardware.is_mock

    def to_joints(self, base: Sequence[float]) -> list[float]:
        """Map base-variable values (base order) to joint positions."""
        return [j.to_joint(float(b)) for j, b in zip(self.joints, base, strict=True)]

    def to_base(self, joints: Sequence[float]) -> list[float]:
        """Map joint positions (joint order) to base-variable values."""
        return [j.to_base(float(q)) for j, q in zip(self.joints, joints, strict=True)]


def _limits(value: Any, key: str) -> JointLimits:
    limits = Section(value, key, _LIMIT_KEYS, bound=MAX_MAGNITUDE)
    for name in sorted(_LIMIT_KEYS):
        limits.raw(name)  # missing ones first, in name order
    position = limits.raw('position')
    if not isinstance(position, Sequence) or isinstance(position, str) or len(position) != 2:
        raise fail(f'{key}.position', f'must be a pair [min, max], got {brief(position)}')
    low = check_number(position[0], f'{key}.position[0]', bound=MAX_MAGNITUDE)
    high = check_number(position[1], f'{key}.position[1]', bound=MAX_MAGNITUDE)
    if not low < high:
        raise fail(f'{key}.position', f'min must be < max, got [{low!r}, {high!r}]')
    return JointLimits(low, high, limits.number('velocity', positive=True),
                       limits.number('acceleration', positive=True))


def _joint(value: Any, key: str) -> JointConfig:
    joint = Section(value, key, _JOINT_KEYS, bound=MAX_MAGNITUDE)
    for name in ('name', 'base_variable', 'limits'):
        joint.raw(name)
    direction = joint.direction()
    scale = joint.number('scale', 1.0, positive=True)
    if scale < 1.0 / MAX_MAGNITUDE:
        raise fail(f'{key}.scale', f'must be at least {1.0 / MAX_MAGNITUDE:g}, got {scale:g}')
    return JointConfig(name=joint.string('name'), base_variable=joint.string('base_variable'),
                       scale=scale, offset=joint.number('offset', 0.0), direction=direction,
                       limits=_limits(joint.raw('limits'), f'{key}.limits'))


def _planner(top: Section) -> PlannerSettings:
    from gait_mechanics.timing import MAX_PERIOD, MIN_PERIOD  # the gaits' own bounds

    planner = top.section('planner', _PLANNER_KEYS)
    defaults = PlannerSettings()
    max_cycles = planner.raw('max_cycles', defaults.max_cycles)
    if isinstance(max_cycles, bool) or not isinstance(max_cycles, int) or \
            not 1 <= max_cycles <= _MAX_CYCLES:
        raise fail('planner.max_cycles', f'must be an integer >= 1 and <= {_MAX_CYCLES}, '
                   f'got {brief(max_cycles)}')
    period = planner.number('default_period', defaults.default_period, positive=True)
    if not MIN_PERIOD <= period <= MAX_PERIOD:
        raise fail('planner.default_period', f'must be in [{MIN_PERIOD:g}, {MAX_PERIOD:g}] '
                   f'seconds, got {period:g}')
    spacing = planner.number('knot_spacing', defaults.knot_spacing, positive=True)
    if spacing > _MAX_KNOT_SPACING:
        raise fail('planner.knot_spacing', f'must be at most {_MAX_KNOT_SPACING:g} s, got '
                   f'{spacing:g}')
    return PlannerSettings(default_period=period, knot_spacing=spacing, max_cycles=max_cycles)


def _system_reference(system: str, path: Path | None) -> str:
    """
    Return the reference every loader takes for a file's ``system`` entry.

    A built-in id stays; a user's system (an id on GAIT_SYSTEM_PATH, or a description file,
    relative paths against the robot file's directory) becomes its file's absolute path.
    """
    from gait_mechanics.errors import ModelError
    from gait_mechanics.registry import is_file_reference, resolve_system  # no sympy

    if system in KNOWN_SYSTEMS:
        return system
    given = system
    if is_file_reference(system):
        given = os.path.expanduser(system)
        if not os.path.isabs(given) and path is not None:
            given = os.path.join(os.path.dirname(os.path.abspath(path)), given)
        given = os.path.abspath(given)
    try:
        source = resolve_system(given)
    except ModelError as exc:
        if not is_file_reference(given) and str(exc).startswith('unknown system'):
            known = elide(', '.join(known_systems()), 300, quote=False)
            raise fail('system', f'unknown system {brief(system)}; known systems: {known} '
                       '(files are looked for on GAIT_SYSTEM_PATH, or give a description '
                       'file)') from None
        raise fail('system', elide(str(exc).splitlines()[0].rstrip('.'), 300,
                                   quote=False)) from None
    return source.id if source.builtin else str(source.path)


def known_systems() -> tuple[str, ...]:
    """Return the system ids a robot file may name: built-ins, then GAIT_SYSTEM_PATH's."""
    from gait_mechanics.registry import list_systems

    return tuple(s.id for s in list_systems(errors=[]))


def _description(system: str) -> Any:
    """Return a system's base variables and parameters (what the file is checked against)."""
    from gait_mechanics.errors import ModelError
    from gait_mechanics.registry import system_facts  # compiled metadata or the YAML: no sympy

    try:
        return system_facts(system)
    except ModelError as exc:
        raise fail('system', elide(str(exc).splitlines()[0].rstrip('.'), 300,
                                   quote=False)) from None


def _parameter_set(top: Section, description: Any) -> str | None:
    name = top.string('parameter_set', 'default')
    if name == 'default':
        return None
    if name not in description.parameter_sets:
        known = ', '.join(['default', *description.parameter_sets])
        raise fail('parameter_set', f'unknown parameter set {brief(name)} of '
                   f'{description.id}; known: {known}')
    return name


def _parameters(top: Section, description: Any) -> dict[str, float]:
    known = {p.name: p for p in description.parameters}
    raw = top.section('parameters', None)  # (checked here: the message names the system)
    for name in raw.data:
        if name not in known:
            raise fail(f'parameters.{key_label(name)}', f'not a parameter of '
                       f'{description.id}; its parameters: {", ".join(known)}')
    low_positive, high = PARAMETER_RANGE
    out: dict[str, float] = {}
    for name in raw.data:
        param = known[name]
        number = raw.number(name)
        if param.positive:
            low = low_positive
        else:
            low = 0.0 if param.unit in _NONNEGATIVE_UNITS else -high
        if not low <= number <= high:
            unit = f' {param.unit}' if param.unit else ''
            raise fail(raw.key(name), f'must be in [{low:g}, {high:g}]{unit}, got {number:g}')
        out[name] = number
    return out


def _base_order(joints: tuple[JointConfig, ...], description: Any) -> tuple[JointConfig, ...]:
    """Return the joints in the system's base-variable order (one joint per base variable)."""
    base = tuple(description.base_names)
    for i, joint in enumerate(joints):
        if joint.base_variable not in base:
            raise fail(f'joints[{i}].base_variable',
                       f'{brief(joint.base_variable)} is not a base variable of '
                       f'{description.id}; its base variables: {", ".join(base)}')
    named = {j.base_variable for j in joints}
    missing = [b for b in base if b not in named]
    if missing:
        raise fail('joints', f'{description.id} has {len(base)} base variable(s) '
                   f'({", ".join(base)}), one joint each; no joint drives '
                   f'{", ".join(missing)}')
    return tuple(sorted(joints, key=lambda j: base.index(j.base_variable)))


def parse_robot(data: Any, *, path: Path | None = None) -> RobotConfig:
    """
    Validate a robot configuration mapping (already parsed YAML) and return it as a record.

    The joints are checked against the system's base variables and kept in their order
    (``joints[i].base_variable`` says which base variable a joint drives); the parameters
    and the parameter set against the system's; the hardware section against the joints.

    :param data: The mapping (see the module docstring for the schema).
    :param path: The file it came from, kept for messages and tools.
    :raises RobotConfigError: On the first schema violation, naming the key path.
    """
    top = Section(data, '', _TOP_KEYS, bound=MAX_MAGNITUDE, label='robot configuration')
    for name in ('robot', 'system', 'joints', 'hardware'):
        top.raw(name)
    robot = top.string('robot')
    system = _system_reference(top.string('system'), path)
    joints = tuple(_joint(j, key) for key, j in top.items('joints'))
    for attr in ('name', 'base_variable'):
        seen: set[str] = set()
        for i, j in enumerate(joints):
            value = getattr(j, attr)
            if value in seen:
                raise fail(f'joints[{i}].{attr}', f'duplicate {brief(value)}')
            seen.add(value)
    system_description = _description(system)
    ordered = _base_order(joints, system_description)
    # the channels and motors follow the joints' (base-variable) order
    hardware = parse_hardware(top.raw('hardware'), tuple(j.name for j in ordered))
    description = top.string('description', '', allow_empty=True)
    planner = _planner(top)
    return RobotConfig(
        robot=robot,
        description=description,
        system=system,
        parameter_set=_parameter_set(top, system_description),
        parameters=_parameters(top, system_description),
        joints=ordered,
        planner=planner,
        hardware=hardware,
        twin=parse_twin(top),
        path=path,
        system_id=system_description.id)
