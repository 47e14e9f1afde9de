"""
Pololu Maestro serial protocol: compact and Pololu framing, optional CRC-7.

Pure functions over bytes, following Pololu's *Maestro Servo Controller User's Guide*
(section "Serial Servo Commands"). A command in the compact protocol is the command byte
(MSB set) followed by 7-bit data bytes; the Pololu protocol prefixes ``0xAA`` and the device
number and sends the command byte with its MSB cleared. With CRC enabled the Maestro expects a
CRC-7 byte after every command (polynomial 0x91 in Pololu's bit-reversed form, see
:func:`crc7`). Targets and positions are in quarter-microseconds; a target of 0 turns the
channel's pulses off.

Host side: ``encode_command`` and the reply decoders (``decode_position``,
``decode_moving_state``, ``decode_errors``). Device side (the emulator): ``decode_command``
and the reply encoders.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from .common import check_range, Decoded, DecodeResult, NeedMore
from .errors import ProtocolError

__all__ = [
    'CMD_GET_ERRORS',
    'CMD_GET_MOVING_STATE',
    'CMD_GET_POSITION',
    'CMD_GO_HOME',
    'CMD_SET_ACCELERATION',
    'CMD_SET_MULTIPLE_TARGETS',
    'CMD_SET_SPEED',
    'CMD_SET_TARGET',
    'ERROR_BITS',
    'ERR_SERIAL_CRC',
    'ERR_SERIAL_PROTOCOL',
    'MAX_CHANNELS',
    'POLOLU_START',
    'GetErrors',
    'GetMovingState',
    'GetPosition',
    'GoHome',
    'MaestroCommand',
    'MaestroFraming',
    'MaestroPacket',
    'SetAcceleration',
    'SetMultipleTargets',
    'SetSpeed',
    'SetTarget',
    'crc7',
    'decode_command',
    'decode_errors',
    'decode_moving_state',
    'decode_position',
    'encode_command',
    'encode_errors_reply',
    'encode_moving_state_reply',
    'encode_position_reply',
    'reply_length',
]

CMD_SET_TARGET = 0x84
CMD_SET_SPEED = 0x87
CMD_SET_ACCELERATION = 0x89
CMD_GET_POSITION = 0x90
CMD_GET_MOVING_STATE = 0x93
CMD_SET_MULTIPLE_TARGETS = 0x9F
CMD_GET_ERRORS = 0xA1
CMD_GO_HOME = 0xA2
POLOLU_START = 0xAA
#: Channels of the largest Maestro (Mini Maestro 24).
MAX_CHANNELS = 24
_MAX14 = 0x3FFF

#: Error bits reported by Get Errors (User's Guide, "Errors").
ERROR_BITS = {
    0: 'serial signal error', 1: 'serial overrun error', 2: 'serial buffer full',
    3: 'serial CRC error', 4: 'serial protocol error', 5: 'serial timeout error',
    6: 'script stack error', 7: 'script call stack error', 8: 'script program counter error',
}
ERR_SERIAL_CRC = 1 << 3
ERR_SERIAL_PROTOCOL = 1 << 4


@dataclass(frozen=True)
class MaestroFraming:
    """How commands are framed: ``compact`` or ``pololu`` (with device number), CRC or not."""

    protocol: Literal['compact', 'pololu'] = 'compact'
    device_number: int = 12
    crc: bool = False

    def __post_init__(self) -> None:
        """Validate the fields."""
        if self.protocol not in ('compact', 'pololu'):
            raise ProtocolError(
                f"protocol: must be 'compact' or 'pololu', got {self.protocol!r}.")
        check_range('device_number', self.device_number, 0, 127)


@dataclass(frozen=True)
class SetTarget:
    """Set Target (0x84): channel, target in quarter-microseconds (0 = pulses off)."""

    channel: int
    target: int


@dataclass(frozen=True)
class SetMultipleTargets:
    """Set Multiple Targets (0x9F, Mini Maestro): targets of consecutive channels."""

    first_channel: int
    targets: tuple[int, ...]


@dataclass(frozen=True)
class SetSpeed:
    """Set Speed (0x87): limit in 0.25 us per 10 ms (0 = unlimited)."""

    channel: int
    speed: int


@dataclass(frozen=True)
class SetAcceleration:
    """Set Acceleration (0x89): limit in 0.25 us per 10 ms per 80 ms (0 = unlimited)."""

    channel: int
    acceleration: int


@dataclass(frozen=True)
class GetPosition:
    """Get Position (0x90): replies two bytes, little endian, quarter-microseconds."""

    channel: int


@dataclass(frozen=True)
class GetMovingState:
    """Get Moving State (0x93): replies 0x01 while any servo moves, else 0x00."""


@dataclass(frozen=True)
class GetErrors:
    """Get Errors (0xA1): replies the error bits, two bytes little endian, and clears them."""


@dataclass(frozen=True)
class GoHome:
    """Go Home (0xA2): every channel to its home (or off) setting."""


MaestroCommand = (SetTarget | SetMultipleTargets | SetSpeed | SetAcceleration | GetPosition
                  | GetMovingState | GetErrors | GoHome)


@dataclass(frozen=True)
class MaestroPacket:
    """A decoded command; ``device`` is the Pololu-protocol device number (None: compact)."""

    command: MaestroCommand
    device: int | None


def crc7(data: bytes) -> int:
    """
    Return Pololu's CRC-7 of ``data``.

    Per byte: xor it into the CRC; per bit: if the low bit is set, xor 0x91; then shift right
    (the polynomial x^7 + x^3 + 1 in reversed bit order). Pololu's example: ``83 01`` -> 0x17.
    """
    crc = 0
    for byte in data:
        crc ^= byte
        for _ in range(8):
            if crc & 1:
                crc ^= 0x91
            crc >>= 1
    return crc


def _u14(name: str, value: int) -> bytes:
    check_range(name, value, 0, _MAX14)
    return bytes((value & 0x7F, (value >> 7) & 0x7F))


def _channel(value: int) -> int:
    return check_range('channel', value, 0, MAX_CHANNELS - 1)


def _payload(command: MaestroCommand) -> tuple[int, bytes]:
    if isinstance(command, SetTarget):
        return CMD_SET_TARGET, bytes((_channel(command.channel),)) + _u14('target', command.target)
    if isinstance(command, SetMultipleTargets):
        count = len(command.targets)
        check_range('targets (count)', count, 1, MAX_CHANNELS)
        _channel(command.first_channel)
        check_range('first_channel + count', command.first_channel + count, 1, MAX_CHANNELS)
        body = b''.join(_u14(f'targets[{i}]', t) for i, t in enumerate(command.targets))
        return CMD_SET_MULTIPLE_TARGETS, bytes((count, command.first_channel)) + body
    if isinstance(command, SetSpeed):
        return CMD_SET_SPEED, bytes((_channel(command.channel),)) + _u14('speed', command.speed)
    if isinstance(command, SetAcceleration):
        check_range('acceleration', command.acceleration, 0, 255)
        return (CMD_SET_ACCELERATION, bytes((_channel(command.channel),))
                + _u14('acceleration', command.acceleration))
    if isinstance(command, GetPosition):
        return CMD_GET_POSITION, bytes((_channel(command.channel),))
    if isinstance(command, GetMovingState):
        return CMD_GET_MOVING_STATE, b''
    if isinstance(command, GetErrors):
        return CMD_GET_ERRORS, b''
    if isinstance(command, GoHome):
        return CMD_GO_HOME, b''
    raise ProtocolError(f'command: not a Maestro command, got {command!r}.')


def encode_command(command: MaestroCommand, framing: MaestroFraming = MaestroFraming()) -> bytes:
    """
    Return the bytes of ``command`` in the given framing.

    Example: ``SetTarget(2, 6000)`` (1500 us) in the compact protocol is ``84 02 70 2E``.

    :raises ProtocolError: When a field is out of range (message names it).
    """
    code, payload = _payload(command)
    if framing.protocol == 'pololu':
        packet = bytes((POLOLU_START, framing.device_number, code & 0x7F)) + payload
    else:
        packet = bytes((code,)) + payload
    if framing.crc:
        packet += bytes((crc7(packet),))
    return packet


def _payload_length(code: int, buf: bytes, start: int) -> int | None:
    """Return the payload length of ``code`` (None if the count byte is not there yet)."""
    if code in (CMD_SET_TARGET, CMD_SET_SPEED, CMD_SET_ACCELERATION):
        return 3
    if code == CMD_GET_POSITION:
        return 1
    if code in (CMD_GET_MOVING_STATE, CMD_GET_ERRORS, CMD_GO_HOME):
        return 0
    if code == CMD_SET_MULTIPLE_TARGETS:
        if len(buf) <= start:
            return None
        count = buf[start]
        if not 1 <= count <= MAX_CHANNELS:
            raise ProtocolError(f'Set Multiple Targets: count must be 1..24, got {count}.')
        return 2 + 2 * count
    raise ProtocolError(f'command byte: unknown Maestro command 0x{code:02X}.')


def _command_from(code: int, data: bytes) -> MaestroCommand:
    def u14(i: int) -> int:
        return data[i] | (data[i + 1] << 7)

    if (code in (CMD_SET_TARGET, CMD_SET_SPEED, CMD_SET_ACCELERATION, CMD_GET_POSITION)
            and data[0] >= MAX_CHANNELS):
        raise ProtocolError(f'channel: must be 0..23, got {data[0]}.')
    if code == CMD_SET_TARGET:
        return SetTarget(data[0], u14(1))
    if code == CMD_SET_SPEED:
        return SetSpeed(data[0], u14(1))
    if code == CMD_SET_ACCELERATION:
        return SetAcceleration(data[0], min(u14(1), 255))
    if code == CMD_GET_POSITION:
        return GetPosition(data[0])
    if code == CMD_SET_MULTIPLE_TARGETS:
        count, first = data[0], data[1]
        if first + count > MAX_CHANNELS:
            raise ProtocolError(
                f'Set Multiple Targets: channels {first}..{first + count - 1} beyond 23.')
        return SetMultipleTargets(first, tuple(u14(2 + 2 * i) for i in range(count)))
    if code == CMD_GET_MOVING_STATE:
        return GetMovingState()
    if code == CMD_GET_ERRORS:
        return GetErrors()
    return GoHome()


def decode_command(buf: bytes, *, crc: bool = False) -> DecodeResult[MaestroPacket]:
    """
    Decode one command from the front of ``buf`` (device side), in either framing.

    :param crc: Whether the device expects a CRC-7 byte after each command.
    :returns: :class:`Decoded` with a :class:`MaestroPacket`, or :class:`NeedMore`.
    :raises ProtocolError: On a data byte where a command byte must be, an unknown command,
        a data byte with its MSB set, or a CRC mismatch ("CRC" in the message).
    """
    if not buf:
        return NeedMore(1)
    first = buf[0]
    device: int | None = None
    if first == POLOLU_START:
        if len(buf) < 3:
            return NeedMore(3 - len(buf))
        device, code = buf[1], buf[2]
        if device & 0x80 or code & 0x80:
            raise ProtocolError('Pololu protocol: device number and command need MSB clear.')
        code |= 0x80
        header = 3
    elif first & 0x80:
        code, header = first, 1
    else:
        raise ProtocolError(f'command byte: expected MSB set, got 0x{first:02X}.')
    length = _payload_length(code, buf, header)
    if length is None:
        return NeedMore(1)
    total = header + length + (1 if crc else 0)
    if len(buf) < total:
        return NeedMore(total - len(buf))
    data = bytes(buf[header:header + length])
    if any(b & 0x80 for b in data):
        raise ProtocolError('data byte: MSB set inside a command (serial protocol error).')
    if crc:
        expected = crc7(bytes(buf[:total - 1]))
        if buf[total - 1] != expected:
            raise ProtocolError(
                f'CRC mismatch: got 0x{buf[total - 1]:02X}, expected 0x{expected:02X}.')
    return Decoded(MaestroPacket(_command_from(code, data), device), total)


def reply_length(command: MaestroCommand) -> int:
    """Return the number of reply bytes the Maestro sends for ``command`` (0 for writes)."""
    if isinstance(command, GetPosition | GetErrors):
        return 2
    if isinstance(command, GetMovingState):
        return 1
    return 0


def decode_position(buf: bytes) -> DecodeResult[int]:
    """
    Decode a Get Position reply: two bytes, little endian, quarter-microseconds.

    :raises ProtocolError: When the value exceeds the 14-bit range a target can have.
    """
    if len(buf) < 2:
        return NeedMore(2 - len(buf))
    value = buf[0] | (buf[1] << 8)
    if value > _MAX14:
        raise ProtocolError(f'position: {value} beyond the 14-bit target range (corrupted?).')
    return Decoded(value, 2)


def decode_moving_state(buf: bytes) -> DecodeResult[bool]:
    """Decode a Get Moving State reply: 0x00 or 0x01 (anything else raises ProtocolError)."""
    if not buf:
        return NeedMore(1)
    if buf[0] not in (0, 1):
        raise ProtocolError(f'moving state: expected 0x00 or 0x01, got 0x{buf[0]:02X}.')
    return Decoded(bool(buf[0]), 1)


def decode_errors(buf: bytes) -> DecodeResult[int]:
    """Decode a Get Errors reply: error bits, two bytes little endian (bits 0..8 defined)."""
    if len(buf) < 2:
        return NeedMore(2 - len(buf))
    value = buf[0] | (buf[1] << 8)
    if value >> 9:
        raise ProtocolError(f'error bits: 0x{value:04X} has undefined bits set.')
    return Decoded(value, 2)


def encode_position_reply(position: int) -> bytes:
    """Return the device's reply to Get Position."""
    check_range('position', position, 0, _MAX14)
    return bytes((position & 0xFF, position >> 8))


def encode_moving_state_reply(moving: bool) -> bytes:
    """Return the device's reply to Get Moving State."""
    return b'\x01' if moving else b'\x00'


def encode_errors_reply(errors: int) -> bytes:
    """Return the device's reply to Get Errors."""
    check_range('errors', errors, 0, 0x1FF)
    return bytes((errors & 0xFF, errors >> 8))
