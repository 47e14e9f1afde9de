"""
Helpers shared by the gaitctl verbs that talk to the running suite (rclpy imported lazily).

``gaitctl`` verbs open a short-lived node in a fresh context, call a service or an action
with a timeout, print the answer and exit; nothing here keeps state between calls.
"""

from __future__ import annotations

from collections.abc import Iterator
import contextlib
import json
from pathlib import Path
import sys
from typing import Any

__all__ = ['GaitctlError', 'ask_planner', 'call_service', 'find_executable',
           'message_to_dict', 'print_json', 'ros_node', 'spin_until']


class GaitctlError(RuntimeError):
    """A gaitctl verb failed (the message is printed, exit code 1)."""


def find_executable(package: str, executable: str) -> Path:
    """
    Return the installed executable ``lib/<package>/<executable>`` of a package.

    The package's prefix comes from the ament index (``get_package_prefix``, as ``ros2 run``
    finds it).

    :raises GaitctlError: When the package is not installed or has no such executable (lists
        the package's executables).
    """
    from ament_index_python.packages import get_package_prefix, PackageNotFoundError

    try:
        lib = Path(get_package_prefix(package)) / 'lib' / package
    except (PackageNotFoundError, ValueError, OSError):
        raise GaitctlError(f'package {package!r} not found on AMENT_PREFIX_PATH '
                           '(source the workspace, or use scripts/env).') from None
    candidate = lib / executable
    if candidate.is_file():
        return candidate
    known = sorted(p.name for p in lib.iterdir() if p.is_file()) if lib.is_dir() else []
    raise GaitctlError(f'package {package!r} has no executable {executable!r}; '
                       f'executables: {", ".join(known) or "none"}.')


@contextlib.contextmanager
def ros_node(name: str) -> Iterator[Any]:
    """Yield a node in a fresh rclpy context; shut the context down afterwards."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node(name, context=context,
                             start_parameter_services=False, enable_rosout=False)
    try:
        yield node
    finally:
        node.destroy_node()
        if context.ok():
            rclpy.shutdown(context=context)


def call_service(node: Any, srv_type: Any, name: str, request: Any,
                 timeout: float = 10.0, retries: int = 0) -> Any:
    """
    Call a service and return the response.

    Waits up to ``timeout`` for the service to appear, then up to ``timeout`` for an answer.
    With ``retries`` (only for idempotent services), the request is sent again when no answer
    came within an equal share of that wait; an answer to any of the copies counts.

    :raises GaitctlError: When the service does not appear or answer within ``timeout``.
    """
    from rclpy.task import Future

    client = node.create_client(srv_type, name)
    try:
        if not client.wait_for_service(timeout_sec=timeout):
            raise GaitctlError(f'service {name} not available after {timeout:g} s '
                               '(is the suite running? try: gaitctl up ROBOT --mock).')
        answered = Future()  # done as soon as any copy is answered (ends the spin early)

        def settle(_: Any) -> None:
            if not answered.done():
                answered.set_result(True)

        attempts = 1 + max(0, retries)
        futures: list[Any] = []
        for _ in range(attempts):
            futures.append(client.call_async(request))
            futures[-1].add_done_callback(settle)
            spin_until(node, answered, timeout / attempts)
            done = [f for f in futures if f.done()]
            if done:
                return done[0].result()
        sent = f' (request sent {attempts} times)' if attempts > 1 else ''
        raise GaitctlError(f'service {name} did not answer within {timeout:g} s{sent}.')
    finally:
        node.destroy_client(client)


def spin_until(node: Any, future: Any, timeout: float) -> None:
    """Spin ``node`` in its own context until ``future`` is done or ``timeout`` passes."""
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    try:
        executor.spin_until_future_complete(future, timeout_sec=timeout)
    finally:
        executor.remove_node(node)
        executor.shutdown()


def message_to_dict(msg: Any) -> Any:
    """Return a ROS message as plain Python data (for --json)."""
    if hasattr(msg, 'get_fields_and_field_types'):
        return {name: message_to_dict(getattr(msg, name))
                for name in msg.get_fields_and_field_types()}
    if isinstance(msg, list | tuple):
        return [message_to_dict(v) for v in msg]
    if hasattr(msg, 'tolist'):
        return msg.tolist()
    if isinstance(msg, float) and msg != msg:
        return None
    return msg


def print_json(data: Any) -> None:
    """Print data as indented JSON on stdout."""
    json.dump(data, sys.stdout, indent=2, default=str)
    sys.stdout.write('\n')


def ask_planner(verb: str, srv_type: Any, service: str, request: Any, timeout: float,
                as_json: bool) -> tuple[Any, int | None]:
    """
    Call a planner service for ``gaitctl VERB``; return ``(response, exit code or None)``.

    The planner's services are idempotent, so a request left unanswered for half the
    ``timeout`` is sent once more (a full request queue or the middleware can lose a request
    or its answer).

    An exit code means the answer is already printed (``--json``: the whole response) or the
    call or the request failed (the reason on stderr); None means the verb prints the
    successful response itself.
    """
    try:
        with ros_node(f'gaitctl_{verb}') as node:
            response = call_service(node, srv_type, service, request, timeout, retries=1)
    except GaitctlError as exc:
        print(f'gaitctl {verb}: {exc}', file=sys.stderr)
        return None, 1
    if as_json:
        print_json(message_to_dict(response))
        return response, 0 if response.success else 1
    if not response.success:
        print(f'gaitctl {verb}: {response.message}', file=sys.stderr)
        return response, 1
    return response, None
