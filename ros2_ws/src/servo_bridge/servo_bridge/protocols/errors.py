"""The one error class of the protocol layer."""

from __future__ import annotations

__all__ = ['ProtocolError']


class ProtocolError(ValueError):
    """
    Bytes that no frame of the protocol can start with, or a value no frame can carry.

    ``skip`` tells a decoding loop how many leading bytes to discard before it retries
    (1 unless the protocol knows where the bad frame ends, as a line-based one does).
    """

    def __init__(self, message: str, *, skip: int = 1) -> None:
        """Store the message and how many bytes to skip."""
        super().__init__(message)
        self.skip = max(1, int(skip))
