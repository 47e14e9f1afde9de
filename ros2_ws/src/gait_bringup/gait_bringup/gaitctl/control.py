"""``gaitctl stop|pause|resume``: the executor's ~/stop (hold), ~/pause and ~/resume."""

from __future__ import annotations

import argparse
import sys

from gait_bringup.gaitctl._args import node_name, seconds
from gait_bringup.gaitctl._ros import call_service, GaitctlError, ros_node

__all__ = ['register', 'trigger']


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``stop``, ``pause`` and ``resume`` verbs."""
    for verb, text in (('stop', 'stop the executor: the robot holds its position'),
                       ('pause', 'pause the running trajectory (hold in place)'),
                       ('resume', 'resume a paused trajectory')):
        parser = subparsers.add_parser(verb, help=text, description=text.capitalize() + '.')
        parser.add_argument('--executor', type=node_name, default='/gait_executor',
                            help='executor node name')
        parser.add_argument('--timeout', type=seconds, default=5.0, help='seconds to wait')
        parser.set_defaults(func=trigger, service=verb)


def trigger(args: argparse.Namespace) -> int:
    """Call the executor's Trigger service; 0 on success."""
    from std_srvs.srv import Trigger

    try:
        with ros_node(f'gaitctl_{args.service}') as node:
            response = call_service(node, Trigger, f'{args.executor}/{args.service}',
                                    Trigger.Request(), args.timeout)
    except GaitctlError as exc:
        print(f'gaitctl {args.service}: {exc}', file=sys.stderr)
        return 1
    stream = sys.stdout if response.success else sys.stderr
    print(f'{args.service}: {response.message}', file=stream)
    return 0 if response.success else 1
