"""
Lynxmotion SSC-32 / SSC-32U ASCII protocol.

Pure functions over bytes, following the *SSC-32U User's Guide*: every command is a line of
ASCII ended by a carriage return. A group move ``#<ch>P<pw>[S<spd>]...[T<ms>]`` moves all its
servos so that they arrive together (``S`` in microseconds per second per servo, ``T`` the
time of the whole move in milliseconds). ``Q`` answers ``.`` when the previous move is done
and ``+`` while it runs; ``QP <ch>`` answers one byte per queried channel, the pulse width
divided by 10 (several ``QP`` in one line answer in order). ``VER`` answers the firmware
version, ended by a carriage return. Spaces between tokens are allowed, as on the device.
"""

from __future__ import annotations

from dataclasses import dataclass
import re

from .common import check_range, Decoded, DecodeResult, NeedMore
from .errors import ProtocolError

__all__ = [
    'MAX_CHANNELS',
    'MAX_LINE',
    'MAX_PULSE_US',
    'MIN_PULSE_US',
    'GroupMove',
    'QueryMovement',
    'QueryPulse',
    'ServoMove',
    'Ssc32Command',
    'Version',
    'decode_command',
    'decode_movement',
    'decode_pulses',
    'decode_version',
    'encode_command',
    'encode_movement_reply',
    'encode_pulses_reply',
    'encode_version_reply',
    'reply_length',
]

MAX_CHANNELS = 32
MIN_PULSE_US = 500
MAX_PULSE_US = 2500
#: Longest line the decoder waits for before it declares the input garbage.
MAX_LINE = 512
CR = 0x0D


@dataclass(frozen=True)
class ServoMove:
    """One servo of a group move: pulse width in us (0 = off), optional speed in us/s."""

    channel: int
    pulse_us: int
    speed: int | None = None


@dataclass(frozen=True)
class GroupMove:
    """A group move: the servos arrive together after ``time_ms`` (None: as fast as allowed)."""

    moves: tuple[ServoMove, ...]
    time_ms: int | None = None


@dataclass(frozen=True)
class QueryMovement:
    """``Q``: ask whether the previous move is done."""


@dataclass(frozen=True)
class QueryPulse:
    """``QP <ch> [QP <ch> ...]``: the pulse widths of the channels, one byte each."""

    channels: tuple[int, ...]


@dataclass(frozen=True)
class Version:
    """``VER``: the firmware version line."""


Ssc32Command = GroupMove | QueryMovement | QueryPulse | Version


def _pulse(name: str, value: int) -> int:
    check_range(name, value, 0, MAX_PULSE_US)
    if value and value < MIN_PULSE_US:
        raise ProtocolError(f'{name}: must be 0 (off) or {MIN_PULSE_US}..{MAX_PULSE_US} us, '
                            f'got {value}.')
    return value


def encode_command(command: Ssc32Command) -> bytes:
    r"""
    Return the line of ``command``, ended by a carriage return.

    Example: ``GroupMove((ServoMove(0, 1500, 100), ServoMove(1, 1600)), 500)`` is
    ``b'#0P1500S100#1P1600T500\\r'``.

    :raises ProtocolError: When a field is out of range (message names it).
    """
    if isinstance(command, GroupMove):
        if not command.moves:
            raise ProtocolError('moves: a group move needs at least one servo.')
        parts = []
        for i, move in enumerate(command.moves):
            check_range(f'moves[{i}].channel', move.channel, 0, MAX_CHANNELS - 1)
            text = f'#{move.channel}P{_pulse(f"moves[{i}].pulse_us", move.pulse_us)}'
            if move.speed is not None:
                text += f'S{check_range(f"moves[{i}].speed", move.speed, 0, 65535)}'
            parts.append(text)
        if command.time_ms is not None:
            parts.append(f'T{check_range("time_ms", command.time_ms, 0, 65535)}')
        line = ''.join(parts)
    elif isinstance(command, QueryMovement):
        line = 'Q'
    elif isinstance(command, QueryPulse):
        if not command.channels:
            raise ProtocolError('channels: QP needs at least one channel.')
        for i, ch in enumerate(command.channels):
            check_range(f'channels[{i}]', ch, 0, MAX_CHANNELS - 1)
        line = ' '.join(f'QP {ch}' for ch in command.channels)
    elif isinstance(command, Version):
        line = 'VER'
    else:
        raise ProtocolError(f'command: not an SSC-32 command, got {command!r}.')
    return line.encode('ascii') + b'\r'


_MOVE = re.compile(r'#(\d{1,3})P(\d{1,5})(?:S(\d{1,5}))?')
_TIME = re.compile(r'T(\d{1,5})')
_QP = re.compile(r'QP(\d{1,3})')


def _parse_group(text: str, skip: int) -> GroupMove:
    moves = []
    pos = 0
    while pos < len(text) and text[pos] == '#':
        m = _MOVE.match(text, pos)
        if m is None:
            raise ProtocolError(f'group move: cannot parse {text[pos:pos + 12]!r}.', skip=skip)
        ch, pw = int(m.group(1)), int(m.group(2))
        if ch >= MAX_CHANNELS:
            raise ProtocolError(f'channel: must be 0..31, got {ch}.', skip=skip)
        if pw > MAX_PULSE_US or 0 < pw < MIN_PULSE_US:
            raise ProtocolError(f'pulse: must be 0 or 500..2500 us, got {pw}.', skip=skip)
        speed = int(m.group(3)) if m.group(3) is not None else None
        if speed is not None and speed > 65535:
            raise ProtocolError(f'speed: must be <= 65535, got {speed}.', skip=skip)
        moves.append(ServoMove(ch, pw, speed))
        pos = m.end()
    time_ms = None
    if pos < len(text):
        m = _TIME.fullmatch(text, pos)
        if m is None or int(m.group(1)) > 65535:
            raise ProtocolError(f'group move: unexpected {text[pos:pos + 12]!r}.', skip=skip)
        time_ms = int(m.group(1))
    return GroupMove(tuple(moves), time_ms)


def decode_command(buf: bytes) -> DecodeResult[Ssc32Command]:
    """
    Decode one command line from the front of ``buf`` (device side).

    :returns: :class:`Decoded` (consuming the line and its carriage return) or
        :class:`NeedMore` while no carriage return has arrived.
    :raises ProtocolError: On a line that is not a command (``skip`` covers the whole line),
        or when :data:`MAX_LINE` bytes arrive without a carriage return.
    """
    end = bytes(buf[:MAX_LINE + 1]).find(b'\r')
    if end < 0:
        if len(buf) > MAX_LINE:
            raise ProtocolError(f'line: no carriage return within {MAX_LINE} bytes.',
                                skip=MAX_LINE)
        return NeedMore(1)
    skip = end + 1
    raw = bytes(buf[:end])
    if any(b < 0x20 or b > 0x7E for b in raw):
        raise ProtocolError('line: non-printable byte in an ASCII command.', skip=skip)
    text = raw.decode('ascii').upper().replace(' ', '')
    if not text:
        raise ProtocolError('line: empty command.', skip=skip)
    if text.startswith('#'):
        command: Ssc32Command = _parse_group(text, skip)
    elif text == 'Q':
        command = QueryMovement()
    elif text == 'VER':
        command = Version()
    elif text.startswith('QP'):
        channels = []
        pos = 0
        while pos < len(text):
            m = _QP.match(text, pos)
            if m is None or int(m.group(1)) >= MAX_CHANNELS:
                raise ProtocolError(f'QP: cannot parse {text[pos:pos + 8]!r}.', skip=skip)
            channels.append(int(m.group(1)))
            pos = m.end()
        command = QueryPulse(tuple(channels))
    else:
        raise ProtocolError(f'line: unknown command {text[:16]!r}.', skip=skip)
    return Decoded(command, skip)


def reply_length(command: Ssc32Command) -> int | None:
    """Return the reply length of ``command`` (0 for moves, None for a CR-ended line)."""
    if isinstance(command, QueryMovement):
        return 1
    if isinstance(command, QueryPulse):
        return len(command.channels)
    if isinstance(command, Version):
        return None
    return 0


def decode_movement(buf: bytes) -> DecodeResult[bool]:
    """Decode the reply to ``Q``: True while moving (``+``), False when done (``.``)."""
    if not buf:
        return NeedMore(1)
    if buf[0] == ord('+'):
        return Decoded(True, 1)
    if buf[0] == ord('.'):
        return Decoded(False, 1)
    raise ProtocolError(f"Q reply: expected '.' or '+', got 0x{buf[0]:02X}.")


def decode_pulses(buf: bytes, count: int) -> DecodeResult[tuple[int, ...]]:
    """
    Decode the reply to ``count`` ``QP`` queries: pulse widths in microseconds.

    :raises ProtocolError: On a byte that is neither 0 (pulses off) nor 50..250.
    """
    check_range('count', count, 1, MAX_CHANNELS)
    if len(buf) < count:
        return NeedMore(count - len(buf))
    values = tuple(buf[:count])
    for i, v in enumerate(values):
        if v and not MIN_PULSE_US // 10 <= v <= MAX_PULSE_US // 10:
            raise ProtocolError(f'QP reply[{i}]: {v} is not a pulse/10 in 50..250.')
    return Decoded(tuple(10 * v for v in values), count)


def decode_version(buf: bytes) -> DecodeResult[str]:
    """Decode the reply to ``VER``: printable ASCII ended by a carriage return."""
    end = bytes(buf[:65]).find(b'\r')
    if end < 0:
        if len(buf) > 64:
            raise ProtocolError('VER reply: no carriage return within 64 bytes.')
        return NeedMore(1)
    raw = bytes(buf[:end])
    if not raw or any(b < 0x20 or b > 0x7E for b in raw):
        raise ProtocolError('VER reply: expected printable ASCII.')
    return Decoded(raw.decode('ascii'), end + 1)


def encode_movement_reply(moving: bool) -> bytes:
    """Return the device's reply to ``Q``."""
    return b'+' if moving else b'.'


def encode_pulses_reply(pulses_us: tuple[int, ...]) -> bytes:
    """Return the device's reply to ``QP``: each pulse width divided by 10, one byte each."""
    return bytes(min(255, max(0, round(p / 10))) for p in pulses_us)


def encode_version_reply(text: str) -> bytes:
    """Return the device's reply to ``VER``."""
    return text.encode('ascii') + b'\r'
