"""
``gaitctl execute ROBOT GAIT --cycles N``: run a gait by the ExecuteGait action.

The client never waits unboundedly: ``--timeout`` bounds the whole execution (past it the goal
is canceled and the robot holds), and an accepted goal whose planner sends no feedback for
``FEEDBACK_SILENCE`` seconds (the planner sends at least a heartbeat every half second while a
goal is active) ends the command with a message naming the planner. A goal that the planner
aborts because the executor or the bridge went silent says which node is gone. With
``--record DIR`` the recorder is started first, and the goal is sent only once it records.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from typing import Any

from gait_bringup.gaitctl._ros import GaitctlError, message_to_dict, print_json, ros_node
from gait_bringup.gaitctl.plan import add_request_arguments, gait_request

__all__ = ['FEEDBACK_SILENCE', 'RECORDER_START_TIMEOUT', 'execute', 'progress_bar',
           'register']

#: Seconds without feedback from the planner after which an accepted goal is given up.
FEEDBACK_SILENCE = 5.0
#: Seconds the recorder gets to open its bag and subscribe to the suite's topics.
RECORDER_START_TIMEOUT = 20.0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``execute`` verb."""
    parser = subparsers.add_parser(
        'execute', help='plan and execute a gait on the running robot (action)',
        description='Send an ExecuteGait goal to the planner and show its progress; Ctrl-C '
                    'cancels the goal (the robot holds), and so does reaching --timeout '
                    '(default 600 s for the whole execution). The command also ends, with '
                    'exit code 1, when the planner sends no feedback for '
                    f'{FEEDBACK_SILENCE:g} s.')
    add_request_arguments(parser)
    parser.add_argument('--json', action='store_true', help='print the result as JSON')
    parser.add_argument('--record', default='', metavar='DIR',
                        help='record the suite topics into a rosbag2 bag at DIR for the '
                             'duration of the execution (the goal is sent once recording '
                             'has started)')
    parser.set_defaults(func=execute, timeout=600.0)


def progress_bar(progress: float, width: int = 30) -> str:
    """Return a text progress bar such as ``[#######.......]  45%``."""
    p = min(1.0, max(0.0, progress))
    filled = round(p * width)
    return '[' + '#' * filled + '.' * (width - filled) + f'] {100 * p:5.1f}%'


def _pose(coords: list[str], values: Any) -> str:
    return ' '.join(f'{c}={v:+.3f}' for c, v in zip(coords, values, strict=False))


def execute(args: argparse.Namespace) -> int:
    """Run the goal (recording it when ``--record DIR`` is given); return the exit code."""
    deadline = time.monotonic() + args.timeout
    record_error = ''
    try:
        with ros_node('gaitctl_execute') as node:
            client = _connect(node, args, deadline)
            recorder = _start_recorder(node, args.record, deadline) if args.record else None
            try:
                result = _run_goal(node, client, args, deadline)
            finally:
                if recorder is not None:
                    time.sleep(0.5)  # the last odometry and executor state
                    record_error = _finish_recorder(recorder, args.record)
    except GaitctlError as exc:
        print(f'gaitctl execute: {exc}', file=sys.stderr)
        code = 1
    else:
        code = _print_result(args, result)
    if record_error:
        print(f'gaitctl execute: {record_error}', file=sys.stderr)
        return 1
    return code


def _remaining(deadline: float, at_most: float) -> float:
    return max(0.0, min(at_most, deadline - time.monotonic()))


def _connect(node: Any, args: argparse.Namespace, deadline: float) -> Any:
    """Return an ExecuteGait client whose server is up."""
    from gait_interfaces.action import ExecuteGait
    from rclpy.action import ActionClient

    client = ActionClient(node, ExecuteGait, f'{args.planner}/execute_gait')
    if not client.wait_for_server(timeout_sec=_remaining(deadline, 10.0)):
        raise GaitctlError(f'action {args.planner}/execute_gait not available (is '
                           'the suite running? try: gaitctl up ROBOT --mock).')
    return client


# --- recording --------------------------------------------------------------------------
def _start_recorder(node: Any, output: str, deadline: float) -> subprocess.Popen[bytes]:
    """
    Start a recorder_node into ``output`` and wait until it records the suite's topics.

    :raises GaitctlError: When it exits (the bag cannot be created: its own message is on
        stderr) or does not subscribe in time; nothing was sent to the robot then.
    """
    from gait_bringup.gaitctl.up import recorder_command
    from gait_experiments.recorder import DEFAULT_TOPICS

    name = f'gaitctl_execute_recorder_{os.getpid()}'
    argv = [*recorder_command(output), '-r', f'__node:={name}']
    recorder = subprocess.Popen([sys.executable, *argv], stdin=subprocess.DEVNULL)
    limit = time.monotonic() + _remaining(deadline, RECORDER_START_TIMEOUT)
    try:
        while not _recording(node, name, DEFAULT_TOPICS):
            code = recorder.poll()
            if code is not None:
                raise GaitctlError(f'the recorder could not start (exit {code}); no goal '
                                   'was sent.')
            if time.monotonic() > limit:
                raise GaitctlError(f'the recorder did not start recording into {output} '
                                   f'within {RECORDER_START_TIMEOUT:g} s; no goal was sent.')
            time.sleep(0.1)
    except KeyboardInterrupt:
        _finish_recorder(recorder, output)
        raise GaitctlError('interrupted before the goal was sent.') from None
    except BaseException:
        _finish_recorder(recorder, output)
        raise
    return recorder


def _recording(node: Any, name: str, topics: tuple[str, ...]) -> bool:
    """Return True once the recorder ``name`` subscribes to every suite topic on the graph."""
    from gait_experiments.bag import BagError
    from gait_experiments.recorder import import_message_class
    from rclpy.node import NodeNameNonExistentError

    try:
        subscribed = {t for t, _ in node.get_subscriber_names_and_types_by_node(name, '/')}
    except NodeNameNonExistentError:
        return False
    published = set()
    for topic, types in node.get_topic_names_and_types():
        if topic in topics and node.count_publishers(topic) > 0:
            try:  # the recorder skips a topic whose type is not installed
                import_message_class(types[0])
            except BagError:
                continue
            published.add(topic)
    return bool(published) and published <= subscribed


def _finish_recorder(recorder: subprocess.Popen[bytes], output: str) -> str:
    """Stop the recorder (it finishes the bag); return what went wrong, or ''."""
    if recorder.poll() is None:
        recorder.send_signal(signal.SIGINT)  # finishes the bag (metadata, last split)
    if not _wait(recorder, 15.0):
        return f'the recorder did not finish; run gaitctl bag recover {output}'
    if recorder.returncode != 0:
        return f'the recorder failed (exit {recorder.returncode})'
    return ''


def _wait(proc: subprocess.Popen[bytes], timeout: float) -> bool:
    """Wait for ``proc``; kill it and return False when it does not end in time."""
    try:
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        return False
    return True


# --- the goal ---------------------------------------------------------------------------
def _spin_until(executor: Any, future: Any, timeout: float | None) -> bool:
    """Spin until ``future`` is done or ``timeout`` s pass; False on Ctrl-C."""
    deadline = None if timeout is None else time.monotonic() + timeout
    try:
        while not future.done() and (deadline is None or time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        return False
    return True


def _follow(executor: Any, future: Any, heard: list[float], deadline: float) -> str:
    """
    Spin until the result ``future`` is done; return why the wait ended.

    'done', 'interrupted' (Ctrl-C), 'timeout' (``deadline`` passed) or 'silent' (nothing
    heard from the planner, ``heard[0]`` being the last time, for ``FEEDBACK_SILENCE`` s).
    """
    try:
        while not future.done():
            now = time.monotonic()
            if now >= deadline:
                return 'timeout'
            if now - heard[0] > FEEDBACK_SILENCE:
                return 'silent'
            executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        return 'interrupted'
    return 'done'


def _run_goal(node: Any, client: Any, args: argparse.Namespace, deadline: float) -> Any:
    """Send the goal, print feedback as a progress bar, return the result."""
    from gait_interfaces.action import ExecuteGait
    from rclpy.executors import SingleThreadedExecutor

    # With --json, stdout carries only the result; the progress goes to stderr.
    stream = sys.stderr if args.json else sys.stdout
    interactive = stream.isatty()
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    last_line = ['']
    heard = [time.monotonic()]

    def on_feedback(msg: Any) -> None:
        heard[0] = time.monotonic()
        fb = msg.feedback
        if not fb.fiber_coordinates:  # a heartbeat before the plan: nothing to show yet
            return
        line = f'cycle {fb.cycle} {progress_bar(fb.progress)}  predicted ' \
               f'{_pose(fb.fiber_coordinates, fb.predicted_pose)}'
        if fb.measured_available:
            line += f'  measured {_pose(fb.fiber_coordinates, fb.measured_pose)}'
        if interactive:
            print('\r' + line, end='', flush=True, file=stream)
        elif line.split(']')[0] != last_line[0].split(']')[0]:
            print(line, flush=True, file=stream)
        last_line[0] = line

    try:
        goal = ExecuteGait.Goal(request=gait_request(args))
        send = client.send_goal_async(goal, feedback_callback=on_feedback)
        # Ctrl-C before the answer still cancels the goal once it is accepted.
        interrupted = not _spin_until(executor, send, _remaining(deadline, 30.0))
        if interrupted:
            _spin_until(executor, send, 5.0)
        handle = send.result() if send.done() else None
        if handle is None:
            if interrupted:
                raise GaitctlError('interrupted before the planner accepted the goal.')
            raise GaitctlError(f'the planner {args.planner} did not answer the goal (is it '
                               'running?).')
        if not handle.accepted:
            raise GaitctlError('the planner rejected the goal.')
        result_future = handle.get_result_async()
        heard[0] = time.monotonic()
        why = 'interrupted' if interrupted else _follow(executor, result_future, heard,
                                                        deadline)
        if interactive and last_line[0]:
            print(file=stream)
        if why == 'silent':
            # A stalled planner that wakes up must not go on with the goal: ask it to cancel.
            _spin_until(executor, handle.cancel_goal_async(), 1.0)
            raise GaitctlError(
                f'the planner {args.planner} is gone or stalled: no feedback for '
                f'{FEEDBACK_SILENCE:g} s; the goal was given up (gaitctl stop holds the '
                'robot if it still moves).')
        if why in ('interrupted', 'timeout'):
            if why == 'timeout':
                print(f'gaitctl execute: no result within --timeout {args.timeout:g} s.',
                      file=sys.stderr)
            print('gaitctl execute: canceling (the robot holds)...', file=sys.stderr)
            _spin_until(executor, handle.cancel_goal_async(), 5.0)
            _spin_until(executor, result_future, 10.0)
        if not result_future.done():
            raise GaitctlError(f'no result from the planner {args.planner}.')
        return result_future.result().result
    finally:
        executor.remove_node(node)
        executor.shutdown()


def _print_result(args: argparse.Namespace, result: Any) -> int:
    """Print the result (as JSON with ``--json``); return the exit code."""
    if args.json:
        print_json(message_to_dict(result))
        return 0 if result.success else 1
    stream = sys.stdout if result.success else sys.stderr
    print(result.message, file=stream)
    coords = list(result.fiber_coordinates)
    if result.predicted_net_displacement:
        print(f'predicted net: {_pose(coords, result.predicted_net_displacement)}')
    if result.measured_net_displacement:
        print(f'measured net:  {_pose(coords, result.measured_net_displacement)}')
    return 0 if result.success else 1
