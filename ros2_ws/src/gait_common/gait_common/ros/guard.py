"""The guard of every node's message callbacks."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from gait_common.text import elide

__all__ = ['survive']


def survive(node: Any, what: str, callback: Callable[..., Any]) -> Callable[..., None]:
    """
    Return ``callback`` guarded: an exception is logged (at most every 5 s), never raised.

    An exception raised out of a callback ends the executor's spin and with it the node, so
    no message a peer sends may raise one (``what`` names the callback in the log).
    """
    def guarded(*args: Any) -> None:
        try:
            callback(*args)
        except Exception as exc:  # the node keeps running; the message is dropped
            node.get_logger().error(f'{what}: {elide(repr(exc), 400, quote=False)}',
                                    throttle_duration_sec=5.0)

    return guarded
