"""
The ``hardware`` section of a robot configuration, parsed and validated (pure Python).

``parse_hardware(mapping, joint_names)`` turns the raw mapping that
``gait_common.robot_config`` keeps into a :class:`HardwareConfig`; every error is a
:class:`HardwareConfigError` whose message starts with the key path, e.g.
``hardware.channels[1].channel: must be in 0..23 for maestro, got 30.``

Schema (see the robot YAML files)::

    protocol: maestro | ssc32 | roboclaw     (mock is served by mock_bridge_node)
    port: /dev/ttyACM0 | loop:// | ...       (a device path or a pyserial URL)
    baud: 115200
    calibrated: false
    command_timeout: 0.25                    (s, watchdog)
    readback_hz: 20
    reply_timeout: 0.1                       (s, optional)
    maestro: {device_number: 12, protocol: compact, crc: false, multiple_targets: true}
    ssc32: {timed_moves: true}
    roboclaw: {deccel_qpps2: null}
    channels: [{joint, channel, center_us, us_per_rad, direction, min_us, max_us}, ...]
    motors: [{joint, address, motor, counts_per_rev, gear_ratio, direction, zero_offset,
              max_speed_qpps, accel_qpps2}, ...]
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
import math
from typing import Any

from gait_common.text import brief

__all__ = [
    'PROTOCOLS',
    'HardwareConfig',
    'HardwareConfigError',
    'MaestroSettings',
    'MotorChannel',
    'RoboclawSettings',
    'ServoChannel',
    'Ssc32Settings',
    'parse_hardware',
]

#: Protocols the serial bridge speaks, with the channel range each controller has.
PROTOCOLS: dict[str, int] = {'maestro': 24, 'ssc32': 32, 'roboclaw': 2}


class HardwareConfigError(ValueError):
    """The hardware section of a robot configuration is invalid; the message names the key."""


@dataclass(frozen=True)
class ServoChannel:
    """A hobby servo: ``us = center_us + direction * us_per_rad * rad``, clamped to the range."""

    joint: str
    channel: int
    center_us: float
    us_per_rad: float
    direction: int
    min_us: float
    max_us: float


@dataclass(frozen=True)
class MotorChannel:
    """
    A DC motor with a quadrature encoder.

    ``counts = zero_offset + direction * rad / (2 pi) * counts_per_rev * gear_ratio``, with
    ``counts_per_rev`` encoder counts per motor revolution and ``gear_ratio`` motor (sprocket)
    revolutions per joint revolution (the belt drive).
    """

    joint: str
    address: int
    motor: int
    counts_per_rev: float
    gear_ratio: float
    direction: int
    zero_offset: int
    max_speed_qpps: int
    accel_qpps2: int


@dataclass(frozen=True)
class MaestroSettings:
    """Maestro framing and options."""

    device_number: int = 12
    protocol: str = 'compact'
    crc: bool = False
    multiple_targets: bool = True


@dataclass(frozen=True)
class Ssc32Settings:
    """SSC-32 options: ``timed_moves`` appends ``T<ms>`` (the command interval) to moves."""

    timed_moves: bool = True


@dataclass(frozen=True)
class RoboclawSettings:
    """RoboClaw options: deceleration of position moves (None: the motor's acceleration)."""

    deccel_qpps2: int | None = None


@dataclass(frozen=True)
class HardwareConfig:
    """A validated hardware section; ``channels``/``motors`` follow the joint order."""

    protocol: str
    port: str
    baud: int
    calibrated: bool
    command_timeout: float
    readback_hz: float
    reply_timeout: float
    channels: tuple[ServoChannel, ...] = ()
    motors: tuple[MotorChannel, ...] = ()
    maestro: MaestroSettings = field(default_factory=MaestroSettings)
    ssc32: Ssc32Settings = field(default_factory=Ssc32Settings)
    roboclaw: RoboclawSettings = field(default_factory=RoboclawSettings)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Return the joints the hardware drives, in order."""
        items = self.motors if self.protocol == 'roboclaw' else self.channels
        return tuple(item.joint for item in items)

    def with_port(self, port: str) -> HardwareConfig:
        """Return a copy with another port (the ``port`` parameter override)."""
        from dataclasses import replace

        if not port:
            raise HardwareConfigError('port: the override must not be empty.')
        return replace(self, port=port)


_TOP = frozenset({'protocol', 'port', 'baud', 'calibrated', 'command_timeout', 'readback_hz',
                  'reply_timeout', 'maestro', 'ssc32', 'roboclaw', 'channels', 'motors'})
_SERVO_KEYS = ('joint', 'channel', 'center_us', 'us_per_rad', 'direction', 'min_us', 'max_us')
_MOTOR_KEYS = ('joint', 'address', 'motor', 'counts_per_rev', 'gear_ratio', 'direction',
               'zero_offset', 'max_speed_qpps', 'accel_qpps2')
_BAUDS = (1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, 250000, 460800)
#: Largest magnitude of a hardware number: what a 32-bit controller field holds.
_MAX_MAGNITUDE = 2 ** 31 - 1


def _fail(key: str, message: str) -> HardwareConfigError:
    return HardwareConfigError(f'hardware.{key}: {message}.')


def _number(mapping: Mapping[str, Any], key: str, path: str, default: Any = None, *,
            positive: bool = False, integer: bool = False) -> Any:
    value = mapping.get(key, default)
    if value is None:
        raise _fail(f'{path}{key}', 'missing')
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _fail(f'{path}{key}', f'must be a number, got {brief(value)}')
    if isinstance(value, float) and not math.isfinite(value):
        raise _fail(f'{path}{key}', f'must be finite, got {brief(value)}')
    if abs(value) > _MAX_MAGNITUDE:
        raise _fail(f'{path}{key}', f'must be at most {_MAX_MAGNITUDE} in magnitude, got '
                    f'{brief(value)}')
    if integer and value != int(value):
        raise _fail(f'{path}{key}', f'must be an integer, got {brief(value)}')
    if positive and not value > 0:
        raise _fail(f'{path}{key}', f'must be > 0, got {brief(value)}')
    return int(value) if integer else float(value)


def _bool(mapping: Mapping[str, Any], key: str, path: str, default: bool) -> bool:
    value = mapping.get(key, default)
    if not isinstance(value, bool):
        raise _fail(f'{path}{key}', f'must be true or false, got {brief(value)}')
    return value


def _direction(mapping: Mapping[str, Any], path: str) -> int:
    value = mapping.get('direction', 1)
    if value not in (1, -1) or isinstance(value, bool):
        raise _fail(f'{path}direction', f'must be 1 or -1, got {brief(value)}')
    return int(value)


def _mapping(value: Any, key: str) -> Mapping[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise _fail(key, f'must be a mapping, got {type(value).__name__}')
    return value


def _unknown(mapping: Mapping[str, Any], allowed: Sequence[str] | frozenset[str],
             key: str) -> None:
    extra = sorted((k for k in mapping if k not in allowed), key=str)
    if extra:
        first = extra[0] if isinstance(extra[0], str) and extra[0].isidentifier() and \
            len(extra[0]) <= 40 else brief(extra[0], 40)
        raise _fail(f'{key}{first}', f'unknown key; allowed: {", ".join(sorted(allowed))}')


def _joint(item: Mapping[str, Any], path: str, joint_names: Sequence[str],
           seen: dict[str, str]) -> str:
    joint = item.get('joint')
    if not isinstance(joint, str) or not joint:
        raise _fail(f'{path}joint', f'missing or not a name: {brief(joint)}')
    if joint not in joint_names:
        raise _fail(f'{path}joint', f'unknown joint {brief(joint)}; joints: '
                    f'{", ".join(joint_names)}')
    if joint in seen:
        raise _fail(f'{path}joint', f'joint {brief(joint)} already driven by {seen[joint]}')
    seen[joint] = path.rstrip('.')
    return joint


def _servo(item: Any, i: int, protocol: str, joint_names: Sequence[str],
           seen: dict[str, str], used: dict[int, str]) -> ServoChannel:
    path = f'channels[{i}].'
    item = _mapping(item, path.rstrip('.'))
    _unknown(item, _SERVO_KEYS, path)
    joint = _joint(item, path, joint_names, seen)
    channel = _number(item, 'channel', path, integer=True)
    limit = PROTOCOLS[protocol]
    if not 0 <= channel < limit:
        raise _fail(f'{path}channel', f'must be in 0..{limit - 1} for {protocol}, got {channel}')
    if channel in used:
        raise _fail(f'{path}channel', f'channel {channel} already used by {used[channel]}')
    used[channel] = path.rstrip('.')
    min_us = _number(item, 'min_us', path, positive=True)
    max_us = _number(item, 'max_us', path, positive=True)
    if not min_us < max_us:
        raise _fail(f'{path}min_us', f'pulse range inverted: min_us {min_us:g} must be < '
                    f'max_us {max_us:g}')
    low, high = (500.0, 2500.0) if protocol == 'ssc32' else (64.0, 4095.75)
    if min_us < low or max_us > high:
        raise _fail(f'{path}min_us', f'pulse range [{min_us:g}, {max_us:g}] us outside what '
                    f'{protocol} can send ([{low:g}, {high:g}])')
    center = _number(item, 'center_us', path, positive=True)
    if not min_us <= center <= max_us:
        raise _fail(f'{path}center_us', f'must lie in [{min_us:g}, {max_us:g}], got {center:g}')
    return ServoChannel(joint, channel, center, _number(item, 'us_per_rad', path, positive=True),
                        _direction(item, path), min_us, max_us)


def _motor(item: Any, i: int, joint_names: Sequence[str], seen: dict[str, str],
           used: dict[int, str]) -> MotorChannel:
    path = f'motors[{i}].'
    item = _mapping(item, path.rstrip('.'))
    _unknown(item, _MOTOR_KEYS, path)
    joint = _joint(item, path, joint_names, seen)
    address = _number(item, 'address', path, 128, integer=True)
    if not 0x80 <= address <= 0x87:
        raise _fail(f'{path}address', f'must be in 128..135, got {address}')
    motor = _number(item, 'motor', path, integer=True)
    if motor not in (1, 2):
        raise _fail(f'{path}motor', f'must be 1 or 2, got {motor}')
    key = address * 10 + motor
    if key in used:
        raise _fail(f'{path}motor', f'motor {motor} at address {address} already used by '
                    f'{used[key]}')
    used[key] = path.rstrip('.')
    speed = _number(item, 'max_speed_qpps', path, positive=True, integer=True)
    accel = _number(item, 'accel_qpps2', path, positive=True, integer=True)
    return MotorChannel(
        joint, address, motor, _number(item, 'counts_per_rev', path, positive=True),
        _number(item, 'gear_ratio', path, positive=True), _direction(item, path),
        _number(item, 'zero_offset', path, 0, integer=True), speed, accel)


def parse_hardware(mapping: Mapping[str, Any], joint_names: Sequence[str]) -> HardwareConfig:
    """
    Validate a hardware section against the robot's joints.

    :param mapping: The raw ``hardware`` mapping of a robot configuration.
    :param joint_names: The robot's joints; each must be driven by exactly one channel/motor.
    :returns: The validated configuration, channels/motors in joint order.
    :raises HardwareConfigError: Naming the key path of the first problem found.
    """
    if not isinstance(mapping, Mapping):
        raise HardwareConfigError(f'hardware: must be a mapping, got {type(mapping).__name__}.')
    hw = mapping
    _unknown(hw, _TOP, '')
    protocol = hw.get('protocol')
    if protocol is None:
        raise _fail('protocol', f'missing; expected one of {", ".join(PROTOCOLS)}')
    if protocol == 'mock':
        raise _fail('protocol', "'mock' is simulated by mock_bridge_node, not the serial "
                    'bridge')
    if not isinstance(protocol, str) or protocol not in PROTOCOLS:
        raise _fail('protocol', f'unknown protocol {brief(protocol)}; expected one of '
                    f'{", ".join(PROTOCOLS)}')
    port = hw.get('port')
    if not isinstance(port, str) or not port.strip():
        raise _fail('port', f'missing; give a device path or a pyserial URL (got '
                    f'{brief(port)})')
    baud = _number(hw, 'baud', '', 115200, integer=True)
    if baud not in _BAUDS:
        raise _fail('baud', f'must be one of {", ".join(map(str, _BAUDS))}, got {baud}')
    command_timeout = _number(hw, 'command_timeout', '', 0.25, positive=True)
    readback_hz = _number(hw, 'readback_hz', '', 20.0, positive=True)
    if readback_hz > 1000:
        raise _fail('readback_hz', f'must be <= 1000, got {readback_hz:g}')
    reply_timeout = _number(hw, 'reply_timeout', '', 0.1, positive=True)
    calibrated = _bool(hw, 'calibrated', '', False)
    seen: dict[str, str] = {}
    used: dict[int, str] = {}
    channels: tuple[ServoChannel, ...] = ()
    motors: tuple[MotorChannel, ...] = ()
    maestro, ssc32, roboclaw = MaestroSettings(), Ssc32Settings(), RoboclawSettings()
    if protocol == 'roboclaw':
        items = hw.get('motors')
        if not isinstance(items, Sequence) or isinstance(items, str) or not items:
            raise _fail('motors', 'missing or empty; roboclaw needs one motor per joint')
        motors = tuple(_motor(m, i, joint_names, seen, used) for i, m in enumerate(items))
        block = _mapping(hw.get('roboclaw'), 'roboclaw')
        _unknown(block, ('deccel_qpps2',), 'roboclaw.')
        deccel = block.get('deccel_qpps2')
        if deccel is not None:
            deccel = _number(block, 'deccel_qpps2', 'roboclaw.', positive=True, integer=True)
        roboclaw = RoboclawSettings(deccel)
    else:
        items = hw.get('channels')
        if not isinstance(items, Sequence) or isinstance(items, str) or not items:
            raise _fail('channels', f'missing or empty; {protocol} needs one channel per joint')
        channels = tuple(_servo(c, i, protocol, joint_names, seen, used)
                         for i, c in enumerate(items))
        if protocol == 'maestro':
            block = _mapping(hw.get('maestro'), 'maestro')
            _unknown(block, ('device_number', 'protocol', 'crc', 'multiple_targets'),
                     'maestro.')
            device = _number(block, 'device_number', 'maestro.', 12, integer=True)
            if not 0 <= device <= 127:
                raise _fail('maestro.device_number', f'must be in 0..127, got {device}')
            framing = block.get('protocol', 'compact')
            if framing not in ('compact', 'pololu'):
                raise _fail('maestro.protocol',
                            f"must be 'compact' or 'pololu', got {brief(framing)}")
            maestro = MaestroSettings(device, framing, _bool(block, 'crc', 'maestro.', False),
                                      _bool(block, 'multiple_targets', 'maestro.', True))
        else:
            block = _mapping(hw.get('ssc32'), 'ssc32')
            _unknown(block, ('timed_moves',), 'ssc32.')
            ssc32 = Ssc32Settings(_bool(block, 'timed_moves', 'ssc32.', True))
    missing = [j for j in joint_names if j not in seen]
    if missing:
        key = 'motors' if protocol == 'roboclaw' else 'channels'
        raise _fail(key, f'no entry drives joint(s) {", ".join(missing)}')
    order = {name: i for i, name in enumerate(joint_names)}
    channels = tuple(sorted(channels, key=lambda c: order[c.joint]))
    motors = tuple(sorted(motors, key=lambda m: order[m.joint]))
    return HardwareConfig(protocol, port.strip(), baud, calibrated, command_timeout,
                          readback_hz, reply_timeout, channels, motors, maestro, ssc32,
                          roboclaw)
