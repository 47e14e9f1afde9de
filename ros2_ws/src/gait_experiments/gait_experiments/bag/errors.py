"""Error class of the bag subsystem."""

from __future__ import annotations

__all__ = ['BagError']


class BagError(Exception):
    """A bag cannot be written, read, recovered or described; the message says why and where."""
