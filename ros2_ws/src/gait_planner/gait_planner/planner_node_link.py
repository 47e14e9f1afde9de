"""
The serial link as the serial bridge reports it on ``/diagnostics``, for ExecuteGait.

:class:`LinkWatch` keeps the last status named :data:`LINK_STATUS_NAME` (published by
``servo_bridge_node`` a few times a second and at once when the link changes). The link is
lost while that status says ``link: down`` or ``answering: false``; the planner then refuses
new goals and aborts the running one with a message that names the port, and forgets the
joint state it had (the bridge publishes no ``/joint_states`` meanwhile, so the next plan
waits for a fresh one). Without a serial bridge (the mock bridge publishes no diagnostics)
nothing is ever reported lost.
"""

from __future__ import annotations

from collections.abc import Callable
import threading
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from gait_common.names import LINK_STATUS_NAME
from gait_common.text import clip as text_clip

__all__ = ['LINK_STATUS_NAME', 'LinkWatch', 'clip', 'link_problem']

#: Longest text quoted from a diagnostic in a message.
MAX_TEXT = 200


def clip(text: str, limit: int = MAX_TEXT) -> str:
    """Return ``text`` on one line, elided to ``limit`` characters (MAX_TEXT by default)."""
    return text_clip(text, limit)


def link_problem(status: DiagnosticStatus) -> str:
    """Return why the bridge's link is unusable (naming the port), or '' when it is up."""
    values = {kv.key: kv.value for kv in status.values}
    if values.get('link') != 'down' and values.get('answering') != 'false':
        return ''
    port = values.get('port') or status.hardware_id.partition(':')[2]
    message = clip(status.message) or 'link down'
    if not port:
        return f'the serial bridge has no link: {message}'
    return f'serial link lost on {clip(port, 120)}: {message}'


class LinkWatch:
    """
    The serial bridge's link state, from ``/diagnostics``.

    :param node: The node that subscribes.
    :param callback_group: The subscription's callback group.
    :param on_lost: Called on every status that reports the link lost.
    """

    def __init__(self, node: Any, *, callback_group: Any = None,
                 on_lost: Callable[[], None] | None = None) -> None:
        self._lock = threading.Lock()
        self._problem = ''
        self._on_lost = on_lost
        node.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics_callback,
                                 10, callback_group=callback_group)

    def diagnostics_callback(self, msg: DiagnosticArray) -> None:
        """Take the bridge's link status out of a diagnostics message."""
        for status in msg.status:
            if status.name == LINK_STATUS_NAME:
                self.update(status)

    def update(self, status: DiagnosticStatus) -> None:
        """Record one link status of the bridge."""
        problem = link_problem(status)
        with self._lock:
            self._problem = problem
        if problem and self._on_lost is not None:
            self._on_lost()

    def problem(self) -> str:
        """Return why the link is unusable now, or '' (up, or no serial bridge seen)."""
        with self._lock:
            return self._problem
