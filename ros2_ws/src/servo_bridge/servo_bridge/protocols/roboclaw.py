"""
Basicmicro RoboClaw packet serial protocol.

Pure functions over bytes, following the *RoboClaw User Manual* ("Packet Serial"): a packet
is the address (0x80..0x87), the command number and its data, multi-byte values big endian.
Write commands end with a CRC16-CCITT (XMODEM: polynomial 0x1021, initial value 0) over the
address, command and data, and the controller answers ``0xFF``. Read commands are sent as
address and command only; the reply is the data followed by a CRC16 computed over the
address, the command and the reply data.

Host side: :func:`encode_request` (and the named helpers), :func:`decode_ack`,
:func:`decode_reply`. Device side (the emulator): :func:`decode_request`,
:func:`encode_reply`.
"""

from __future__ import annotations

from dataclasses import dataclass
import struct

from .common import check_range, Decoded, DecodeResult, NeedMore
from .errors import ProtocolError

__all__ = [
    'ACK',
    'CMD_M1_SPEED',
    'CMD_M1_SPEED_ACCEL',
    'CMD_M1_SPEED_ACCEL_DECCEL_POSITION',
    'CMD_M2_SPEED',
    'CMD_M2_SPEED_ACCEL',
    'CMD_M2_SPEED_ACCEL_DECCEL_POSITION',
    'CMD_MIXED_DUTY',
    'CMD_MIXED_SPEED',
    'CMD_MIXED_SPEED_ACCEL',
    'CMD_MIXED_SPEED_ACCEL_DECCEL_POSITION',
    'CMD_READ_ENCODERS',
    'CMD_READ_ENCODER_M1',
    'CMD_READ_ENCODER_M2',
    'CMD_READ_ISPEEDS',
    'CMD_READ_SPEED_M1',
    'CMD_READ_SPEED_M2',
    'CMD_READ_VERSION',
    'CMD_RESET_ENCODERS',
    'READ_LAYOUTS',
    'WRITE_LAYOUTS',
    'Request',
    'crc16',
    'decode_ack',
    'decode_reply',
    'decode_request',
    'encode_reply',
    'encode_request',
    'mixed_speed_accel_deccel_position',
    'read_encoder',
    'read_speed',
    'reset_encoders',
    'speed_accel_deccel_position',
]

ACK = 0xFF
CMD_READ_ENCODER_M1 = 16
CMD_READ_ENCODER_M2 = 17
CMD_READ_SPEED_M1 = 18
CMD_READ_SPEED_M2 = 19
CMD_RESET_ENCODERS = 20
CMD_READ_VERSION = 21
CMD_MIXED_DUTY = 34
CMD_M1_SPEED = 35
CMD_M2_SPEED = 36
CMD_MIXED_SPEED = 37
CMD_M1_SPEED_ACCEL = 38
CMD_M2_SPEED_ACCEL = 39
CMD_MIXED_SPEED_ACCEL = 40
CMD_M1_SPEED_ACCEL_DECCEL_POSITION = 65
CMD_M2_SPEED_ACCEL_DECCEL_POSITION = 66
CMD_MIXED_SPEED_ACCEL_DECCEL_POSITION = 67
CMD_READ_ENCODERS = 78
CMD_READ_ISPEEDS = 79

#: Data layout of write commands (struct codes, big endian): I u32, i i32, h i16, B u8.
WRITE_LAYOUTS: dict[int, str] = {
    CMD_RESET_ENCODERS: '',
    CMD_MIXED_DUTY: 'hh',
    CMD_M1_SPEED: 'i', CMD_M2_SPEED: 'i', CMD_MIXED_SPEED: 'ii',
    CMD_M1_SPEED_ACCEL: 'Ii', CMD_M2_SPEED_ACCEL: 'Ii', CMD_MIXED_SPEED_ACCEL: 'Iii',
    CMD_M1_SPEED_ACCEL_DECCEL_POSITION: 'IIIiB',
    CMD_M2_SPEED_ACCEL_DECCEL_POSITION: 'IIIiB',
    CMD_MIXED_SPEED_ACCEL_DECCEL_POSITION: 'IIIiIIIiB',
}
#: Reply layout of read commands (``s`` = a version string ended by LF NUL).
READ_LAYOUTS: dict[int, str] = {
    CMD_READ_ENCODER_M1: 'iB', CMD_READ_ENCODER_M2: 'iB',
    CMD_READ_SPEED_M1: 'iB', CMD_READ_SPEED_M2: 'iB',
    CMD_READ_VERSION: 's',
    CMD_READ_ENCODERS: 'ii', CMD_READ_ISPEEDS: 'ii',
}
_RANGES = {'I': (0, 0xFFFFFFFF), 'i': (-2**31, 2**31 - 1), 'h': (-32768, 32767), 'B': (0, 255)}
_MAX_VERSION = 48


@dataclass(frozen=True)
class Request:
    """A packet from the host: address, command number and its integer arguments."""

    address: int
    command: int
    args: tuple[int, ...] = ()

    @property
    def is_read(self) -> bool:
        """Return True for a read command (no CRC in the request, data in the reply)."""
        return self.command in READ_LAYOUTS


def crc16(data: bytes) -> int:
    """
    Return the CRC16-CCITT (XMODEM: polynomial 0x1021, initial value 0, no reflection).

    Example: ``crc16(bytes([0x80, 0x14])) == 0x492D`` (reset encoders).
    """
    crc = 0
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def _address(address: int) -> int:
    return check_range('address', address, 0x80, 0x87)


def _pack(layout: str, values: tuple[int, ...], what: str) -> bytes:
    if len(values) != len(layout):
        raise ProtocolError(f'{what}: expected {len(layout)} values, got {len(values)}.')
    for i, (code, value) in enumerate(zip(layout, values, strict=True)):
        check_range(f'{what}[{i}]', value, *_RANGES[code])
    return struct.pack('>' + layout, *values)


def encode_request(request: Request) -> bytes:
    """
    Return the bytes of ``request``: reads without CRC, writes with CRC16 appended.

    :raises ProtocolError: For an unknown command or an argument out of range.
    """
    head = bytes((_address(request.address), request.command))
    if request.command in READ_LAYOUTS:
        if request.args:
            raise ProtocolError(f'command {request.command}: a read takes no arguments.')
        return head
    layout = WRITE_LAYOUTS.get(request.command)
    if layout is None:
        raise ProtocolError(f'command: {request.command} is not supported.')
    packet = head + _pack(layout, request.args, f'command {request.command} args')
    return packet + struct.pack('>H', crc16(packet))


def reset_encoders(address: int = 0x80) -> bytes:
    """Return Reset Quadrature Encoder Counters (20); ``80 14 49 2D`` at 0x80."""
    return encode_request(Request(address, CMD_RESET_ENCODERS))


def read_encoder(address: int, motor: int) -> bytes:
    """Return Read Encoder Count M1 (16) or M2 (17)."""
    check_range('motor', motor, 1, 2)
    return encode_request(Request(address, CMD_READ_ENCODER_M1 + motor - 1))


def read_speed(address: int, motor: int) -> bytes:
    """Return Read Encoder Speed M1 (18) or M2 (19)."""
    check_range('motor', motor, 1, 2)
    return encode_request(Request(address, CMD_READ_SPEED_M1 + motor - 1))


def speed_accel_deccel_position(address: int, motor: int, accel: int, speed: int, deccel: int,
                                position: int, buffer: int = 1) -> bytes:
    """
    Return Drive M1/M2 with Speed, Accel, Deccel and Position (65/66).

    Units: qpps^2, qpps, qpps^2, counts; ``buffer`` 1 executes at once, 0 queues.
    """
    check_range('motor', motor, 1, 2)
    return encode_request(Request(address, CMD_M1_SPEED_ACCEL_DECCEL_POSITION + motor - 1,
                                  (accel, speed, deccel, position, buffer)))


def mixed_speed_accel_deccel_position(address: int, m1: tuple[int, int, int, int],
                                      m2: tuple[int, int, int, int], buffer: int = 1) -> bytes:
    """Return command 67: (accel, speed, deccel, position) for M1 then M2, then buffer."""
    return encode_request(Request(address, CMD_MIXED_SPEED_ACCEL_DECCEL_POSITION,
                                  (*m1, *m2, buffer)))


def decode_request(buf: bytes) -> DecodeResult[Request]:
    """
    Decode one packet from the front of ``buf`` (device side).

    :raises ProtocolError: On an address outside 0x80..0x87, an unknown command, or a CRC
        mismatch of a write ("CRC" in the message).
    """
    if not buf:
        return NeedMore(1)
    if not 0x80 <= buf[0] <= 0x87:
        raise ProtocolError(f'address: must be 0x80..0x87, got 0x{buf[0]:02X}.')
    if len(buf) < 2:
        return NeedMore(1)
    address, command = buf[0], buf[1]
    if command in READ_LAYOUTS:
        return Decoded(Request(address, command), 2)
    layout = WRITE_LAYOUTS.get(command)
    if layout is None:
        raise ProtocolError(f'command: {command} is not supported.')
    total = 2 + struct.calcsize('>' + layout) + 2
    if len(buf) < total:
        return NeedMore(total - len(buf))
    packet = bytes(buf[:total - 2])
    got = struct.unpack('>H', bytes(buf[total - 2:total]))[0]
    if got != crc16(packet):
        raise ProtocolError(f'CRC mismatch in command {command}: got 0x{got:04X}, '
                            f'expected 0x{crc16(packet):04X}.')
    args = struct.unpack('>' + layout, packet[2:])
    return Decoded(Request(address, command, tuple(int(a) for a in args)), total)


def reply_length(command: int) -> int | None:
    """Return the reply length of ``command``: 1 (ack) for writes, data + CRC for reads."""
    layout = READ_LAYOUTS.get(command)
    if layout is None:
        return 1 if command in WRITE_LAYOUTS else None
    if layout == 's':
        return None
    return struct.calcsize('>' + layout) + 2


def decode_ack(buf: bytes) -> DecodeResult[None]:
    """Decode the controller's answer to a write: one byte 0xFF."""
    if not buf:
        return NeedMore(1)
    if buf[0] != ACK:
        raise ProtocolError(f'ack: expected 0xFF, got 0x{buf[0]:02X}.')
    return Decoded(None, 1)


def decode_reply(buf: bytes, address: int, command: int) -> DecodeResult[tuple[int, ...] | str]:
    """
    Decode the reply to the read ``command`` sent to ``address`` (host side).

    Returns the values of :data:`READ_LAYOUTS` (encoder counts signed 32-bit, then the status
    byte), or the version string for command 21.

    :raises ProtocolError: On a CRC mismatch ("CRC" in the message) or a malformed version.
    """
    layout = READ_LAYOUTS.get(command)
    if layout is None:
        raise ProtocolError(f'command: {command} is not a read command.')
    head = bytes((_address(address), command))
    if layout == 's':
        end = bytes(buf[:_MAX_VERSION]).find(b'\n\x00')
        if end < 0:
            if len(buf) >= _MAX_VERSION:
                raise ProtocolError('version: no LF NUL within 48 bytes.')
            return NeedMore(1)
        data_len = end + 2
        if len(buf) < data_len + 2:
            return NeedMore(data_len + 2 - len(buf))
        data = bytes(buf[:data_len])
        _check_crc(head + data, bytes(buf[data_len:data_len + 2]), command)
        try:
            text = data[:end].decode('ascii')
        except UnicodeDecodeError as exc:
            raise ProtocolError('version: not ASCII.') from exc
        return Decoded(text, data_len + 2)
    data_len = struct.calcsize('>' + layout)
    if len(buf) < data_len + 2:
        return NeedMore(data_len + 2 - len(buf))
    data = bytes(buf[:data_len])
    _check_crc(head + data, bytes(buf[data_len:data_len + 2]), command)
    return Decoded(tuple(int(v) for v in struct.unpack('>' + layout, data)), data_len + 2)


def _check_crc(covered: bytes, crc_bytes: bytes, command: int) -> None:
    got = struct.unpack('>H', crc_bytes)[0]
    expected = crc16(covered)
    if got != expected:
        raise ProtocolError(f'CRC mismatch in reply to {command}: got 0x{got:04X}, '
                            f'expected 0x{expected:04X}.')


def encode_reply(address: int, command: int, values: tuple[int, ...] | str) -> bytes:
    """
    Return the device's reply to a read: data then CRC16 over address, command and data.

    Example: encoder 1000, status 0 at 0x80 for command 16 -> ``00 00 03 E8 00 71 36``.
    """
    layout = READ_LAYOUTS.get(command)
    if layout is None:
        raise ProtocolError(f'command: {command} is not a read command.')
    if layout == 's':
        if not isinstance(values, str) or len(values) > _MAX_VERSION - 2:
            raise ProtocolError('values: the version must be a string of <= 46 characters.')
        data = values.encode('ascii') + b'\n\x00'
    else:
        if isinstance(values, str):
            raise ProtocolError(f'values: command {command} replies integers.')
        data = _pack(layout, tuple(values), f'reply {command}')
    return data + struct.pack('>H', crc16(bytes((_address(address), command)) + data))
