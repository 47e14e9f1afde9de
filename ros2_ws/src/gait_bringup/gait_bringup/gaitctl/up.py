"""
``gaitctl up ROBOT [--mock]``: start the suite for a robot, as the launch file does.

Starts the planner, the executor and the bridge (the mock bridge for a simulated robot or with
``--mock``, else the serial bridge ``servo_bridge_node``, with ``--port`` passed through), all
with that robot's configuration. Ctrl-C or SIGTERM stops every process cleanly (SIGINT, then
SIGTERM, then SIGKILL after timeouts); the children also get SIGTERM if gaitctl itself dies.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import signal
import subprocess
import sys
import time
from typing import Any

from gait_bringup.gaitctl._ros import find_executable, GaitctlError
from gait_common.robot_config import load_robot, RobotConfigError

__all__ = ['recorder_command', 'register', 'suite_commands', 'up']

_PR_SET_PDEATHSIG = 1


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``up`` verb."""
    parser = subparsers.add_parser(
        'up', help='start planner, executor and bridge for a robot (Ctrl-C stops them)',
        description='Start the suite for ROBOT: gait_planner, gait_executor and the mock '
                    'bridge (simulated robots or --mock) or the serial bridge.')
    parser.add_argument('robot', help='robot configuration id')
    parser.add_argument('--mock', action='store_true',
                        help='use the mock bridge (digital twin) even for a real robot')
    parser.add_argument('--port', default='', help='serial port override for the real bridge')
    parser.add_argument('--lag', type=float, default=0.0,
                        help='mock bridge actuator lag in seconds (0 = ideal)')
    parser.add_argument('--rate', type=float, default=100.0, help='executor rate in Hz')
    parser.add_argument('--record', default='', metavar='DIR',
                        help='also record the suite topics into a rosbag2 bag at DIR '
                             '(recorder_node; the bag is finished when the suite stops)')
    parser.set_defaults(func=up)


def suite_commands(robot: str, *, mock: bool, port: str = '', lag: float = 0.0,
                   rate: float = 100.0, record: str = '') -> list[tuple[str, list[str]]]:
    """
    Return (name, argv) of the suite's processes for a robot.

    :raises GaitctlError: On an unknown robot or a missing executable.
    """
    try:
        config = load_robot(robot)
    except RobotConfigError as exc:
        raise GaitctlError(str(exc)) from exc
    use_mock = mock or config.is_mock
    planner = find_executable('gait_planner', 'planner_node')
    executor = find_executable('gait_executor', 'executor_node')
    commands = [
        ('planner', [str(planner), '--ros-args', '-p', f'robot:={config.robot}']),
        ('executor', [str(executor), '--ros-args', '-p', f'robot:={config.robot}',
                      '-p', f'rate_hz:={float(rate)!r}']),
    ]
    if use_mock:
        bridge = find_executable('servo_bridge', 'mock_bridge_node')
        commands.append(('mock_bridge', [str(bridge), '--ros-args', '-p',
                                         f'robot:={config.robot}', '-p',
                                         f'lag:={float(lag)!r}']))
    else:
        bridge = find_executable('servo_bridge', 'servo_bridge_node')
        argv = [str(bridge), '--ros-args', '-p', f'robot:={config.robot}']
        if port:
            argv += ['-p', f'port:={port}']
        commands.append(('servo_bridge', argv))
    if record:
        commands.append(('recorder', recorder_command(record, config.path)))
    return commands


def recorder_command(output: str, robot_config: Any = None) -> list[str]:
    """Return the argv of a recorder_node writing the suite topics to ``output``."""
    from gait_experiments.recorder import recorder_argv

    exe = find_executable('gait_experiments', 'recorder_node')
    return [str(exe), *recorder_argv(output, robot_config=robot_config)]


def _die_with_parent() -> None:  # pragma: no cover - runs in the child
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL('libc.so.6', use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def _stop_all(procs: list[tuple[str, subprocess.Popen[Any]]]) -> None:
    for sig, wait in ((signal.SIGINT, 5.0), (signal.SIGTERM, 3.0), (signal.SIGKILL, 2.0)):
        alive = [(n, p) for n, p in procs if p.poll() is None]
        if not alive:
            return
        for _, p in alive:
            with contextlib.suppress(ProcessLookupError):
                p.send_signal(sig)
        deadline = time.monotonic() + wait
        for _, p in alive:
            with contextlib.suppress(subprocess.TimeoutExpired):
                p.wait(max(0.0, deadline - time.monotonic()))


def up(args: argparse.Namespace) -> int:
    """Start the processes and wait; return 0 after a clean stop, 1 if a process failed."""
    try:
        commands = suite_commands(args.robot, mock=args.mock, port=args.port, lag=args.lag,
                                  rate=args.rate, record=args.record)
    except GaitctlError as exc:
        print(f'gaitctl up: {exc}', file=sys.stderr)
        return 1
    stopping = False

    def request_stop(signum: int, frame: Any) -> None:
        nonlocal stopping
        stopping = True

    previous = {s: signal.signal(s, request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
    procs: list[tuple[str, subprocess.Popen[Any]]] = []
    status = 0
    try:
        for name, argv in commands:
            procs.append((name, subprocess.Popen([sys.executable, *argv],
                                                 preexec_fn=_die_with_parent)))
        names = ', '.join(n for n, _ in procs)
        print(f'gaitctl up: {args.robot}: {names} running; Ctrl-C to stop.', flush=True)
        while not stopping:
            for name, p in procs:
                code = p.poll()
                if code is not None:
                    print(f'gaitctl up: {name} exited with code {code}; stopping the suite.',
                          file=sys.stderr, flush=True)
                    status = 1
                    stopping = True
                    break
            time.sleep(0.1)
    finally:
        _stop_all(procs)
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    print('gaitctl up: stopped.', flush=True)
    return status
