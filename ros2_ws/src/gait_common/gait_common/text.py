"""Text fit for messages: what a node or a loader echoes of its input is bounded."""

from __future__ import annotations

import math
import reprlib
from typing import Any

__all__ = ['ECHO_LIMIT', 'brief', 'clip', 'elide']

#: Characters of request text a message quotes (longer text is elided in the middle).
ECHO_LIMIT = 64


def elide(text: object, limit: int = ECHO_LIMIT, *, quote: bool = True) -> str:
    """
    Return ``text`` fit for a message: quoted (its repr) or as it is, capped near ``limit``.

    Longer text keeps its head and its tail around ``...`` and says how long it was, so a
    message never carries unbounded input (a 1 MB gait name, a file's content).
    """
    text = str(text)
    if len(text) <= limit:
        return repr(text) if quote else text
    head, tail = text[:max(1, limit * 2 // 3)], text[-max(1, limit // 3):]
    if quote:
        return f'{head!r}...{tail!r} ({len(text)} characters)'
    return f'{head} ... {tail} ({len(text)} characters)'


def clip(text: object, limit: int) -> str:
    """Return ``text`` on one line (white space folded), cut to ``limit`` characters."""
    text = ' '.join(str(text).split())
    return text if len(text) <= limit else text[:limit - 3] + '...'


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxstring, _REPR.maxother = 2, 40, 40
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 4


def brief(value: Any, limit: int = 60) -> str:
    """
    Return a short repr of a value for an error message (elided, one line, bounded).

    Containers show their first few items, long strings their ends, huge integers their size:
    a message never echoes a file's content.
    """
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 64:
        return f'an integer of about {int(value.bit_length() * math.log10(2))} digits'
    try:
        text = _REPR.repr(value)
    except Exception:  # a repr that fails (or overflows) says only the type
        text = f'<{type(value).__name__}>'
    return clip(text, limit)
