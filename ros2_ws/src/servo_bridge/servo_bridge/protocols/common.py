"""
Results of the incremental decoders shared by every protocol module.

A decoder takes the bytes received so far and returns either :class:`Decoded` (a frame and
how many bytes it used) or :class:`NeedMore` (how many more bytes it needs at least), or
raises :class:`~servo_bridge.protocols.errors.ProtocolError`; nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, TypeVar

__all__ = ['DecodeResult', 'Decoded', 'NeedMore', 'check_range']

T = TypeVar('T')


@dataclass(frozen=True)
class Decoded(Generic[T]):
    """A complete frame decoded from the front of a buffer."""

    frame: T
    consumed: int


@dataclass(frozen=True)
class NeedMore:
    """The buffer holds the start of a frame; at least ``needed`` more bytes are required."""

    needed: int


DecodeResult = Decoded[T] | NeedMore


def check_range(name: str, value: int, low: int, high: int) -> int:
    """
    Return ``value`` if ``low <= value <= high``.

    :param name: The argument's name, for the message.
    :raises ProtocolError: When the value is outside the range or not an integer.
    """
    from .errors import ProtocolError

    if isinstance(value, bool) or not isinstance(value, int):
        raise ProtocolError(f'{name}: must be an integer, got {value!r}.')
    if not low <= value <= high:
        raise ProtocolError(f'{name}: must be in {low}..{high}, got {value}.')
    return value
