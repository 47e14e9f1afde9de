"""``gaitctl list [ROBOT|SYSTEM]``: the planner's systems, robots and library gaits."""

from __future__ import annotations

import argparse

from gait_bringup.gaitctl._args import node_name, seconds
from gait_bringup.gaitctl._ros import ask_planner
from gait_common.robot_config import list_robots

__all__ = ['list_gaits', 'register', 'split_target']


def split_target(target: str) -> tuple[str, str]:
    """Return (robot, system) for a command-line target: a robot id if one is known."""
    if not target:
        return '', ''
    return (target, '') if target in list_robots() else ('', target)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``list`` verb."""
    parser = subparsers.add_parser(
        'list', help="list the planner's systems, robots and a robot's or system's gaits",
        description='Call ~/list_gaits of the running planner.')
    parser.add_argument('target', nargs='?', default='', metavar='ROBOT|SYSTEM',
                        help='robot configuration id or mechanics-core system id')
    parser.add_argument('--planner', type=node_name, default='/gait_planner',
                        help='planner node name')
    parser.add_argument('--timeout', type=seconds, default=10.0, help='seconds to wait')
    parser.add_argument('--json', action='store_true', help='print the answer as JSON')
    parser.set_defaults(func=list_gaits)


def list_gaits(args: argparse.Namespace) -> int:
    """Call the service and print the answer; 1 on failure."""
    from gait_interfaces.srv import ListGaits

    robot, system = split_target(args.target)
    response, code = ask_planner('list', ListGaits, f'{args.planner}/list_gaits',
                                 ListGaits.Request(robot=robot, system=system), args.timeout,
                                 args.json)
    if code is not None:
        return code
    print('systems: ' + ', '.join(response.systems))
    print('robots:  ' + ', '.join(response.robots))
    if response.message:
        print(response.message)
    if response.gaits:
        width = max(len(g.name) for g in response.gaits)
        for g in response.gaits:
            extra = ' (reconstruction)' if g.reconstruction else ''
            print(f'  {g.name:<{width}}  {g.gait_type:<14} {g.claim:<8} {g.source}{extra}'
                  f'  {g.description}')
    return 0
