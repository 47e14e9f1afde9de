"""``gaitctl execute ROBOT GAIT --cycles N``: run a gait by the ExecuteGait action."""

from __future__ import annotations

import argparse
import signal
import subprocess
import sys
import time
from typing import Any

from gait_bringup.gaitctl._ros import GaitctlError, message_to_dict, print_json, ros_node
from gait_bringup.gaitctl.plan import add_request_arguments, fill_request

__all__ = ['RECORDER_DISCOVERY', 'execute', 'progress_bar', 'register']

#: Seconds the recorder gets to discover and subscribe to the topics before the goal.
RECORDER_DISCOVERY = 2.0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``execute`` verb."""
    parser = subparsers.add_parser(
        'execute', help='plan and execute a gait on the running robot (action)',
        description='Send an ExecuteGait goal to the planner and show its progress; Ctrl-C '
                    'cancels the goal (the robot holds).')
    add_request_arguments(parser)
    parser.add_argument('--json', action='store_true', help='print the result as JSON')
    parser.add_argument('--record', default='', metavar='DIR',
                        help='record the suite topics into a rosbag2 bag at DIR for the '
                             'duration of the execution')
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
    if not args.record:
        return _execute(args)
    from gait_bringup.gaitctl.up import recorder_command

    try:
        argv = recorder_command(args.record)
    except GaitctlError as exc:
        print(f'gaitctl execute: {exc}', file=sys.stderr)
        return 1
    recorder = subprocess.Popen([sys.executable, *argv], stdin=subprocess.DEVNULL)
    try:
        time.sleep(RECORDER_DISCOVERY)  # let it find and subscribe to the suite's topics
        code = _execute(args)
        time.sleep(0.5)  # the last odometry and executor state
    finally:
        recorder.send_signal(signal.SIGINT)  # finishes the bag (metadata, last split)
        finished = _wait(recorder, 15.0)
    if not finished:
        print('gaitctl execute: the recorder did not finish; run gaitctl bag recover '
              f'{args.record}', file=sys.stderr)
        return 1
    if recorder.returncode != 0:
        print(f'gaitctl execute: the recorder failed (exit {recorder.returncode})',
              file=sys.stderr)
        return 1
    return code


def _wait(proc: subprocess.Popen[bytes], timeout: float) -> bool:
    """Wait for ``proc``; kill it and return False when it does not end in time."""
    try:
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        return False
    return True


def _spin_until(executor: Any, future: Any, timeout: float | None) -> bool:
    """Spin until ``future`` is done or ``timeout`` s pass; False on Ctrl-C."""
    deadline = None if timeout is None else time.monotonic() + timeout
    try:
        while not future.done() and (deadline is None or time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        return False
    return True


def _execute(args: argparse.Namespace) -> int:
    """Send the goal, print feedback as a progress bar, print the result."""
    from gait_interfaces.action import ExecuteGait
    from rclpy.action import ActionClient
    from rclpy.executors import SingleThreadedExecutor

    # With --json, stdout carries only the result; the progress goes to stderr.
    stream = sys.stderr if args.json else sys.stdout
    interactive = stream.isatty()
    try:
        with ros_node('gaitctl_execute') as node:
            client = ActionClient(node, ExecuteGait, f'{args.planner}/execute_gait')
            if not client.wait_for_server(timeout_sec=10.0):
                raise GaitctlError(f'action {args.planner}/execute_gait not available (is '
                                   'the suite running? try: gaitctl up ROBOT --mock).')
            executor = SingleThreadedExecutor(context=node.context)
            executor.add_node(node)
            last_line = ['']

            def on_feedback(msg: Any) -> None:
                fb = msg.feedback
                line = f'cycle {fb.cycle} {progress_bar(fb.progress)}  predicted ' \
                       f'{_pose(fb.fiber_coordinates, fb.predicted_pose)}'
                if fb.measured_available:
                    line += f'  measured {_pose(fb.fiber_coordinates, fb.measured_pose)}'
                if interactive:
                    print('\r' + line, end='', flush=True, file=stream)
                elif line.split(']')[0] != last_line[0].split(']')[0]:
                    print(line, flush=True, file=stream)
                last_line[0] = line

            goal = fill_request(ExecuteGait.Goal(), args)
            send = client.send_goal_async(goal, feedback_callback=on_feedback)
            # Ctrl-C before the answer still cancels the goal once it is accepted.
            interrupted = not _spin_until(executor, send, 30.0)
            if interrupted:
                _spin_until(executor, send, 5.0)
            handle = send.result() if send.done() else None
            if handle is None or not handle.accepted:
                if interrupted:
                    raise GaitctlError('interrupted before the planner accepted the goal.')
                raise GaitctlError('the planner rejected the goal.')
            result_future = handle.get_result_async()
            if interrupted or not _spin_until(executor, result_future, None):
                print('\ngaitctl execute: canceling (the robot holds)...', file=sys.stderr)
                _spin_until(executor, handle.cancel_goal_async(), 5.0)
                _spin_until(executor, result_future, 10.0)
            if interactive and last_line[0]:
                print(file=stream)
            executor.remove_node(node)
            executor.shutdown()
            if not result_future.done():
                raise GaitctlError('no result from the planner.')
            result = result_future.result().result
    except GaitctlError as exc:
        print(f'gaitctl execute: {exc}', file=sys.stderr)
        return 1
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
