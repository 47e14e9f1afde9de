"""
The ``hardware`` section of a robot file: its schema and the protocols the suite speaks.

:func:`parse_hardware` validates the section against the robot's joints (``parse_robot``
calls it for every file) and returns a frozen :class:`HardwareConfig`; errors are
:class:`~gait_common.robot_file.RobotConfigError` naming the key path, e.g.
``hardware.channels[1].channel: must be in 0..23 for maestro, got 30.`` The helpers are
:mod:`gait_common.validation`'s. Turning the section into drivers is servo_bridge's.

Schema (see the robot YAML files)::

    protocol: maestro | ssc32 | roboclaw | mock   (mock: the digital twin, mock_bridge_node)
    calibrated: false                        (default: true for mock, else false)
    command_timeout: 0.25                    (s, watchdog)
    readback_hz: 20
    # the serial protocols only:
    port: /dev/ttyACM0 | loop:// | ...       (a device path or a pyserial URL)
    baud: 115200
    reply_timeout: 0.1                       (s, optional)
    maestro: {device_number: 12, protocol: compact, crc: false, multiple_targets: true}
    ssc32: {timed_moves: true}
    roboclaw: {deccel_qpps2: null}
    channels: [{joint, channel, center_us, us_per_rad, direction, min_us, max_us}, ...]
    motors: [{joint, address, motor, counts_per_rev, gear_ratio, direction, zero_offset,
              max_speed_qpps, accel_qpps2}, ...]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from gait_common.text import brief
from gait_common.validation import fail, Section

__all__ = [
    'HARDWARE_MAX_MAGNITUDE',
    'MOCK_PROTOCOL',
    'PROTOCOLS',
    'SERIAL_PROTOCOLS',
    'SERVO_CHANNELS',
    'SERVO_PULSE_US',
    'HardwareConfig',
    'MaestroSettings',
    'MotorChannel',
    'RoboclawSettings',
    'ServoChannel',
    'Ssc32Settings',
    'parse_hardware',
]

#: The serial protocols: servo_bridge has a driver and an emulator for each (its test checks).
SERIAL_PROTOCOLS: tuple[str, ...] = ('maestro', 'ssc32', 'roboclaw')
#: The simulated robot's protocol (the mock bridge's digital twin, no hardware).
MOCK_PROTOCOL = 'mock'
#: Every protocol a robot file may name.
PROTOCOLS: tuple[str, ...] = (*SERIAL_PROTOCOLS, MOCK_PROTOCOL)
#: Channels of each servo controller (Maestro: the 24-channel model; SSC-32: 32).
SERVO_CHANNELS: dict[str, int] = {'maestro': 24, 'ssc32': 32}
#: Pulse widths each servo controller can send, in microseconds (Maestro: 0.25 us units of a
#: 14-bit target, 64..4095.75 us; SSC-32: 500..2500 us).
SERVO_PULSE_US: dict[str, tuple[float, float]] = {'maestro': (64.0, 4095.75),
                                                  'ssc32': (500.0, 2500.0)}
#: Largest magnitude of a hardware number: what a 32-bit controller field holds.
HARDWARE_MAX_MAGNITUDE = 2 ** 31 - 1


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
    def is_mock(self) -> bool:
        """Return True for a simulated robot (protocol ``mock``: no port, no channels)."""
        return self.protocol == MOCK_PROTOCOL

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Return the joints the hardware drives, in order (none for ``mock``)."""
        items = self.motors if self.protocol == 'roboclaw' else self.channels
        return tuple(item.joint for item in items)

    def with_port(self, port: str) -> HardwareConfig:
        """Return a copy with another port (the ``port`` parameter override)."""
        if not port:
            raise fail('port', 'the override must not be empty')
        return replace(self, port=port)


_COMMON = frozenset({'protocol', 'calibrated', 'command_timeout', 'readback_hz'})
_SERIAL = _COMMON | {'port', 'baud', 'reply_timeout', 'maestro', 'ssc32', 'roboclaw',
                     'channels', 'motors'}
_SERVO_KEYS = ('joint', 'channel', 'center_us', 'us_per_rad', 'direction', 'min_us', 'max_us')
_MOTOR_KEYS = ('joint', 'address', 'motor', 'counts_per_rev', 'gear_ratio', 'direction',
               'zero_offset', 'max_speed_qpps', 'accel_qpps2')
_BAUDS = (1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, 250000, 460800)


def _joint(item: Section, joint_names: Sequence[str], seen: dict[str, str]) -> str:
    joint = item.string('joint')
    key = item.key('joint')
    if joint not in joint_names:
        raise fail(key, f'unknown joint {brief(joint)}; joints: {", ".join(joint_names)}')
    if joint in seen:
        raise fail(key, f'joint {brief(joint)} already driven by {seen[joint]}')
    seen[joint] = item.path
    return joint


def _servo(item: Section, protocol: str, joint_names: Sequence[str], seen: dict[str, str],
           used: dict[int, str]) -> ServoChannel:
    joint = _joint(item, joint_names, seen)
    channel = item.integer('channel')
    limit = SERVO_CHANNELS[protocol]
    if not 0 <= channel < limit:
        raise fail(item.key('channel'), f'must be in 0..{limit - 1} for {protocol}, got '
                   f'{channel}')
    if channel in used:
        raise fail(item.key('channel'), f'channel {channel} already used by {used[channel]}')
    used[channel] = item.path
    min_us = item.number('min_us', positive=True)
    max_us = item.number('max_us', positive=True)
    if not min_us < max_us:
        raise fail(item.key('min_us'), f'pulse range inverted: min_us {min_us:g} must be < '
                   f'max_us {max_us:g}')
    low, high = SERVO_PULSE_US[protocol]
    if min_us < low or max_us > high:
        raise fail(item.key('min_us'), f'pulse range [{min_us:g}, {max_us:g}] us outside '
                   f'what {protocol} can send ([{low:g}, {high:g}])')
    center = item.number('center_us', positive=True)
    if not min_us <= center <= max_us:
        raise fail(item.key('center_us'), f'must lie in [{min_us:g}, {max_us:g}], got '
                   f'{center:g}')
    return ServoChannel(joint, channel, center, item.number('us_per_rad', positive=True),
                        item.direction(), min_us, max_us)


def _motor(item: Section, joint_names: Sequence[str], seen: dict[str, str],
           used: dict[int, str]) -> MotorChannel:
    joint = _joint(item, joint_names, seen)
    address = item.integer('address', 128)
    if not 0x80 <= address <= 0x87:
        raise fail(item.key('address'), f'must be in 128..135, got {address}')
    motor = item.integer('motor')
    if motor not in (1, 2):
        raise fail(item.key('motor'), f'must be 1 or 2, got {motor}')
    if (address, motor) in used:
        raise fail(item.key('motor'), f'motor {motor} at address {address} already used by '
                   f'{used[address, motor]}')
    used[address, motor] = item.path
    speed = item.integer('max_speed_qpps', positive=True)
    accel = item.integer('accel_qpps2', positive=True)
    return MotorChannel(joint, address, motor, item.number('counts_per_rev', positive=True),
                        item.number('gear_ratio', positive=True), item.direction(),
                        item.integer('zero_offset', 0), speed, accel)


def _maestro(hw: Section) -> MaestroSettings:
    block = hw.section('maestro', ('device_number', 'protocol', 'crc', 'multiple_targets'))
    device = block.integer('device_number', 12)
    if not 0 <= device <= 127:
        raise fail(block.key('device_number'), f'must be in 0..127, got {device}')
    framing = block.raw('protocol', 'compact')
    if framing not in ('compact', 'pololu'):
        raise fail(block.key('protocol'), f"must be 'compact' or 'pololu', got {brief(framing)}")
    return MaestroSettings(device, framing, block.boolean('crc', False),
                           block.boolean('multiple_targets', True))


def _roboclaw(hw: Section) -> RoboclawSettings:
    block = hw.section('roboclaw', ('deccel_qpps2',))
    if block.raw('deccel_qpps2', None) is None:  # null: the motor's acceleration
        return RoboclawSettings()
    return RoboclawSettings(block.integer('deccel_qpps2', positive=True))


def parse_hardware(mapping: Any, joint_names: Sequence[str]) -> HardwareConfig:
    """
    Validate a hardware section against the robot's joints.

    :param mapping: The ``hardware`` mapping of a robot file.
    :param joint_names: The robot's joints; for a serial protocol each must be driven by
        exactly one channel/motor.
    :returns: The validated configuration, channels/motors in joint order.
    :raises RobotConfigError: Naming the key path of the first problem found.
    """
    hw = Section(mapping, 'hardware', _SERIAL, bound=HARDWARE_MAX_MAGNITUDE)
    if 'protocol' not in hw:
        raise fail('hardware.protocol', f'missing; expected one of {", ".join(PROTOCOLS)}')
    protocol = hw.raw('protocol')
    if not isinstance(protocol, str) or protocol not in PROTOCOLS:
        raise fail('hardware.protocol', f'unknown protocol {brief(protocol)}; expected one '
                   f'of {", ".join(PROTOCOLS)}')
    mock = protocol == MOCK_PROTOCOL
    if mock:  # no port, no channels: the twin
        hw = Section(mapping, 'hardware', _COMMON, bound=HARDWARE_MAX_MAGNITUDE)
    calibrated = hw.boolean('calibrated', mock)
    command_timeout = hw.number('command_timeout', 0.25, positive=True)
    readback_hz = hw.number('readback_hz', 20.0, positive=True)
    if readback_hz > 1000:
        raise fail('hardware.readback_hz', f'must be <= 1000, got {readback_hz:g}')
    if mock:
        return HardwareConfig(protocol, '', 115200, calibrated, command_timeout, readback_hz,
                              0.1)
    if 'port' not in hw:
        raise fail('hardware.port', 'missing; give a device path or a pyserial URL')
    port = hw.string('port')
    baud = hw.integer('baud', 115200)
    if baud not in _BAUDS:
        raise fail('hardware.baud', f'must be one of {", ".join(map(str, _BAUDS))}, got {baud}')
    reply_timeout = hw.number('reply_timeout', 0.1, positive=True)
    seen: dict[str, str] = {}
    used: dict[Any, str] = {}
    channels: tuple[ServoChannel, ...] = ()
    motors: tuple[MotorChannel, ...] = ()
    maestro, ssc32, roboclaw = MaestroSettings(), Ssc32Settings(), RoboclawSettings()
    if protocol == 'roboclaw':
        motors = tuple(
            _motor(Section(m, key, _MOTOR_KEYS, bound=hw.bound), joint_names, seen, used)
            for key, m in hw.items('motors',
                                   what='missing or empty; roboclaw needs one motor per joint'))
        roboclaw = _roboclaw(hw)
    else:
        channels = tuple(
            _servo(Section(c, key, _SERVO_KEYS, bound=hw.bound), protocol, joint_names, seen,
                   used)
            for key, c in hw.items('channels', what=f'missing or empty; {protocol} needs one '
                                                    'channel per joint'))
        if protocol == 'maestro':
            maestro = _maestro(hw)
        else:
            block = hw.section('ssc32', ('timed_moves',))
            ssc32 = Ssc32Settings(block.boolean('timed_moves', True))
    missing = [j for j in joint_names if j not in seen]
    if missing:
        key = 'motors' if protocol == 'roboclaw' else 'channels'
        raise fail(f'hardware.{key}', f'no entry drives joint(s) {", ".join(missing)}')
    order = {name: i for i, name in enumerate(joint_names)}
    channels = tuple(sorted(channels, key=lambda c: order[c.joint]))
    motors = tuple(sorted(motors, key=lambda m: order[m.joint]))
    return HardwareConfig(protocol, port.strip(), baud, calibrated, command_timeout,
                          readback_hz, reply_timeout, channels, motors, maestro, ssc32,
                          roboclaw)
