"""
argparse value types of the gaitctl verbs: counts, durations and ROS names.

A value outside what the request fields, rclpy's clocks or ROS names can take is a usage
error (exit code 2, argparse's one-line message naming the option), never a traceback from
deep inside a service call, nor a silent clamp.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

from gait_common.ros.names import name_problem, shown

__all__ = ['MAX_SECONDS', 'UINT32_MAX', 'count', 'node_name', 'non_negative_seconds',
           'seconds', 'topic_name']

#: The largest value of the uint32 fields of PlanGait and ExecuteGait (``cycles``).
UINT32_MAX = 2 ** 32 - 1
#: Longest duration accepted, in seconds: rclpy keeps times as int64 nanoseconds (9.2e9 s).
MAX_SECONDS = 1e9


def count(text: str) -> int:
    """Return a whole number in [1, UINT32_MAX] (the ``cycles`` of a gait request)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'must be a whole number, got {shown(text)}') \
            from None
    if not 1 <= value <= UINT32_MAX:
        raise argparse.ArgumentTypeError(f'must be between 1 and {UINT32_MAX}, got '
                                         f'{shown(text.strip())}')
    return value


def _seconds(text: str, *, zero: bool) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'must be a number of seconds, got {shown(text)}') \
            from None
    low = value >= 0.0 if zero else value > 0.0
    if not (low and value <= MAX_SECONDS):  # also refuses nan
        bound = '[0' if zero else '(0'
        raise argparse.ArgumentTypeError(f'must be a number of seconds in {bound}, '
                                         f'{MAX_SECONDS:g}], got {shown(text)}')
    return value


def seconds(text: str) -> float:
    """Return a duration in seconds in (0, MAX_SECONDS] (timeouts, recording durations)."""
    return _seconds(text, zero=False)


def non_negative_seconds(text: str) -> float:
    """Return a duration in seconds in [0, MAX_SECONDS] (offsets and delays)."""
    return _seconds(text, zero=True)


def _ros_name(kind: str) -> Callable[[str], str]:
    def check(text: str) -> str:
        problem = name_problem(text)
        if problem:
            raise argparse.ArgumentTypeError(f'{shown(text)} is not a valid ROS {kind} name: '
                                             f'{problem}')
        return text
    check.__name__ = f'{kind}_name'
    check.__doc__ = f'Return ``text`` if it is a valid ROS {kind} name (rclpy\'s rules).'
    return check


#: A node name (``/gait_planner``), prefix of the services it offers.
node_name = _ros_name('node')
#: A topic name (``/joint_states``).
topic_name = _ros_name('topic')
