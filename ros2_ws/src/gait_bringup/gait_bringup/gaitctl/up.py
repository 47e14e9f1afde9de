"""
``gaitctl up ROBOT [--mock]``: start the suite for a robot, as the launch file does.

Starts the planner, the executor and the bridge (the mock bridge for a simulated robot or with
``--mock``, else the serial bridge ``servo_bridge_node``, with ``--port`` passed through), all
with that robot's configuration: the nodes of :func:`gait_bringup.suite.suite_nodes`, the
launch file's own choice. Ctrl-C or SIGTERM stops every process cleanly (SIGINT, then
SIGTERM, then SIGKILL after timeouts); the children also get SIGTERM if gaitctl itself dies.

ROBOT is a robot id or a robot file's path; a path reaches the nodes as its absolute path, so
they load that very file. Before starting anything, the whole file is validated (its
hardware section included), and the ROS graph of the domain is checked: another
suite on the same ``ROS_DOMAIN_ID`` (its nodes, or any ``/odom`` publisher) is refused, since
two suites would drive the same topics.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import os
import re
import signal
import subprocess
import sys
import time
from typing import Any

from gait_bringup.gaitctl._ros import find_executable, GaitctlError, ros_node
from gait_bringup.suite import NodeSpec, SUITE_NODES, suite_nodes
from gait_common.robot_file import RobotConfigError
from gait_common.twin_schema import TWIN_MODELS

__all__ = ['DISCOVERY_WAIT', 'SUITE_NODES', 'SUITE_TOPICS', 'node_argv', 'recorder_command',
           'register', 'running_suite', 'suite_commands', 'up']

_PR_SET_PDEATHSIG = 1

#: Topics that only one suite on a domain may publish.
SUITE_TOPICS: tuple[str, ...] = ('/odom',)
#: Seconds gaitctl up waits for DDS discovery of another suite (it stops at the first found).
DISCOVERY_WAIT = 3.0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``up`` verb."""
    parser = subparsers.add_parser(
        'up', help='start planner, executor and bridge for a robot (Ctrl-C stops them)',
        description='Start the suite for ROBOT: gait_planner, gait_executor and the mock '
                    'bridge (simulated robots or --mock) or the serial bridge.')
    parser.add_argument('robot', help='robot configuration id or robot file path')
    parser.add_argument('--mock', action='store_true',
                        help='use the mock bridge (digital twin) even for a real robot')
    parser.add_argument('--port', default='', help='serial port override for the real bridge')
    parser.add_argument('--lag', type=float, default=0.0,
                        help='mock bridge actuator lag in seconds (0 = ideal)')
    parser.add_argument('--twin', choices=TWIN_MODELS, default='',
                        help="the mock bridge's twin: the reduced equations or MuJoCo "
                             "(default: the robot file's twin section, else reduced)")
    parser.add_argument('--rate', type=float, default=100.0, help='executor rate in Hz')
    parser.add_argument('--record', default='', metavar='DIR',
                        help='also record the suite topics into a rosbag2 bag at DIR '
                             '(recorder_node; the bag is finished when the suite stops)')
    parser.set_defaults(func=up)


def suite_commands(robot: str, *, mock: bool, port: str = '', lag: float = 0.0,
                   rate: float = 100.0, record: str = '',
                   twin: str = '') -> list[tuple[str, list[str]]]:
    """
    Return (role, argv) of the suite's processes for a robot (an id or a file path).

    The nodes are :func:`gait_bringup.suite.suite_nodes`' (the launch file's too), each run as
    ``<executable> --ros-args -r __node:=<name> -p <parameter>:=<value> ...``. The robot file
    is validated there, so no process starts for a file a node would refuse.

    :raises GaitctlError: On an unknown robot, an invalid file or a missing executable.
    """
    try:
        nodes = suite_nodes(robot, mock=mock, port=port, lag=lag, rate=rate, record=record,
                            twin=twin)
    except RobotConfigError as exc:
        raise GaitctlError(str(exc)) from exc
    return [(node.role, node_argv(node)) for node in nodes]


def node_argv(node: NodeSpec) -> list[str]:
    """Return the command line of one node: its installed executable, name and parameters."""
    argv = [str(find_executable(node.package, node.executable)), '--ros-args',
            '-r', f'__node:={node.name}']
    for name, value in node.parameters.items():
        argv += ['-p', f'{name}:={_parameter_value(value)}']
    return argv


def _parameter_value(value: str | float | bool) -> str:
    """Return a parameter value as ``-p`` text that ROS parses back to the same type and value."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    return _parameter_text(value)


#: Plain words YAML (1.1, as ROS's parameter parser) reads as booleans or null.
_YAML_WORDS = frozenset({'true', 'false', 'yes', 'no', 'on', 'off', 'y', 'n', 'null'})


def _parameter_text(text: str) -> str:
    """
    Return a string as a ``-p name:=value`` value that ROS parses back as that string.

    ROS parses the value as YAML: a plain path (a ``/`` and no special character) or a plain
    name that YAML reads as itself (``sim_trikke``, not ``true`` or ``1e3``) cannot be read as
    anything but a string; anything else becomes a double-quoted YAML scalar with every
    character outside printable ASCII escaped.
    """
    if '/' in text and re.fullmatch(r'[A-Za-z0-9_./+-]+', text):
        return text
    if re.fullmatch(r'[A-Za-z_][A-Za-z0-9_]*', text) and text.lower() not in _YAML_WORDS:
        return text

    def escape(char: str) -> str:
        code = ord(char)
        if 0x20 <= code < 0x7f and char not in '"\\':
            return char
        return f'\\x{code:02x}' if code < 0x100 else f'\\u{code:04x}' if code < 0x10000 \
            else f'\\U{code:08x}'

    return '"' + ''.join(map(escape, text)) + '"'


def running_suite(wait: float = DISCOVERY_WAIT) -> list[str]:
    """
    Return what of a gait suite already runs on this ROS domain (empty: nothing).

    Waits up to ``wait`` seconds for discovery and returns at the first finding: the nodes
    named as in :data:`SUITE_NODES` and the publishers of :data:`SUITE_TOPICS`.
    """
    with ros_node('gaitctl_up_check') as node:
        deadline = time.monotonic() + wait
        while True:
            found = _suite_entities(node)
            if found:
                # Let the rest of that suite be discovered too, and its node names (a publisher
                # is often discovered before the name of its node), for the message.
                names_by = time.monotonic() + 1.5
                time.sleep(0.3)
                while any(_UNKNOWN in f for f in found) and time.monotonic() < names_by:
                    time.sleep(0.1)
                    found = _suite_entities(node)
                found = sorted(set(found) | set(_suite_entities(node)))
                return [f.replace(f'{_UNKNOWN_NS}/{_UNKNOWN}', 'a node not named yet')
                        for f in found]
            if time.monotonic() >= deadline:
                return []
            time.sleep(0.1)


#: What rmw reports for a node whose name is not discovered yet.
_UNKNOWN, _UNKNOWN_NS = '_NODE_NAME_UNKNOWN_', '_NODE_NAMESPACE_UNKNOWN_'


def _suite_entities(node: Any) -> list[str]:
    found = [f'{ns.rstrip("/")}/{name}' for name, ns in node.get_node_names_and_namespaces()
             if name in SUITE_NODES]
    for topic in SUITE_TOPICS:
        for info in node.get_publishers_info_by_topic(topic):
            who = f'{info.node_namespace.rstrip("/")}/{info.node_name}'
            if who not in found:
                found.append(f'{who} (publishing {topic})')
    return found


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


def _check_ranges(args: argparse.Namespace) -> None:
    """Refuse --rate and --lag outside the nodes' parameter ranges before anything starts."""
    from gait_executor.executor_node import RATE_RANGE
    from servo_bridge.mock_bridge_node import LAG_RANGE

    for option, value, (low, high), unit in (('--rate', args.rate, RATE_RANGE, 'Hz'),
                                             ('--lag', args.lag, LAG_RANGE, 's')):
        if not low <= value <= high:  # also refuses nan
            raise GaitctlError(f'{option} {value:g} is outside {low:g}..{high:g} {unit}')


def up(args: argparse.Namespace) -> int:
    """Start the processes and wait; return 0 after a clean stop, 1 if a process failed."""
    try:
        _check_ranges(args)
        commands = suite_commands(args.robot, mock=args.mock, port=args.port, lag=args.lag,
                                  rate=args.rate, record=args.record,
                                  twin=getattr(args, 'twin', ''))
    except GaitctlError as exc:
        print(f'gaitctl up: {exc}', file=sys.stderr)
        return 1
    others = running_suite()
    if others:
        domain = os.environ.get('ROS_DOMAIN_ID', '') or '0'
        shown = ', '.join(others[:6]) + (f' and {len(others) - 6} more' if len(others) > 6
                                         else '')
        print(f'gaitctl up: a gait suite is already running on ROS_DOMAIN_ID {domain} '
              f'({shown}); stop it first, or start this one on another domain '
              f'(ROS_DOMAIN_ID=<n> gaitctl up ...). Not started.', file=sys.stderr)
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
