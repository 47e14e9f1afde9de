"""Text fit for messages: what a node or a loader echoes of its input is bounded."""

from __future__ import annotations

__all__ = ['ECHO_LIMIT', 'clip', 'elide']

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
