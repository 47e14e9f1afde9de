"""
ROS name checks by rclpy's own validators (the ones ``create_publisher``/``create_client`` run).

A name that fails here would make rclpy raise deep inside a verb or a node; checking it first
gives a one-line message instead.
"""

from __future__ import annotations

from gait_common.text import elide

__all__ = ['name_problem', 'shown']

#: Longest part of a user-given name a message repeats.
_SHOWN = 80


def shown(text: str) -> str:
    """Return ``text`` quoted for a message, elided to a bounded length."""
    return elide(text, _SHOWN)


def name_problem(name: str, *, service: bool = False) -> str:
    """
    Return why ``name`` is not a valid ROS topic (or service) name; '' when it is valid.

    Relative names (``joint_states``, ``~/x``) are expanded as for a node ``/gaitctl`` first,
    as rclpy does when it creates the endpoint.
    """
    from rclpy.exceptions import NameValidationException
    from rclpy.expand_topic_name import expand_topic_name
    from rclpy.validate_full_topic_name import validate_full_topic_name
    from rclpy.validate_topic_name import validate_topic_name

    if not isinstance(name, str) or not name:
        return 'a ROS name must be a non-empty string'
    try:
        validate_topic_name(name, is_service=service)
        validate_full_topic_name(expand_topic_name(name, 'gaitctl', '/'), is_service=service)
    except NameValidationException as exc:
        # rclpy's text is 'Invalid topic name: REASON:\n  NAME\n  ^': keep the reason.
        first = str(exc).splitlines()[0].rstrip(':')
        return first.split(': ', 1)[-1]
    except (ValueError, RuntimeError) as exc:  # expansion of a malformed substitution
        return str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return ''
