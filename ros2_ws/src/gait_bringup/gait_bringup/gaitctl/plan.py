"""``gaitctl plan ROBOT|SYSTEM [GAIT] [--expr E ...] [--direction D]``: call ~/plan_gait."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from gait_bringup.gaitctl._args import count, node_name, seconds
from gait_bringup.gaitctl._ros import ask_planner
from gait_bringup.gaitctl.list import split_target

if TYPE_CHECKING:
    from gait_interfaces.msg import GaitRequest

__all__ = ['add_request_arguments', 'gait_request', 'plan', 'register']


def add_request_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the PlanGait request fields (shared by ``plan`` and ``execute``)."""
    parser.add_argument('target', metavar='ROBOT|SYSTEM',
                        help='robot configuration id or mechanics-core system id')
    parser.add_argument('gait', nargs='?', default='', help='library gait name')
    parser.add_argument('--expr', action='append', default=[], metavar='E',
                        help='expression in t, once per base variable (instead of GAIT)')
    parser.add_argument('--direction', default='', metavar='GOAL',
                        help="direction goal such as +x, -y, +theta (instead of GAIT)")
    parser.add_argument('--period', type=float, default=0.0,
                        help='seconds per cycle (0: the planner default)')
    parser.add_argument('--cycles', type=count, default=1, help='number of cycles')
    parser.add_argument('--amplitude', type=float, default=0.0,
                        help='amplitude scale about the gait centre (0: 1.0)')
    parser.add_argument('--planner', type=node_name, default='/gait_planner',
                        help='planner node name')
    parser.add_argument('--timeout', type=seconds, default=30.0, help='seconds to wait')


def gait_request(args: argparse.Namespace) -> GaitRequest:
    """Return the GaitRequest (of a PlanGait request or an ExecuteGait goal) of the arguments."""
    from gait_interfaces.msg import GaitRequest

    robot, system = split_target(args.target)
    request = GaitRequest()
    request.robot = robot
    request.system = system
    request.gait = args.gait
    request.expressions = list(args.expr)
    request.period = float(args.period)
    request.cycles = int(args.cycles)
    request.amplitude_scale = float(args.amplitude)
    request.direction_goal = args.direction
    return request


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``plan`` verb."""
    parser = subparsers.add_parser(
        'plan', help='plan a gait and print the prediction (no motion)',
        description='Call ~/plan_gait of the running planner and print the result.')
    add_request_arguments(parser)
    parser.add_argument('--json', action='store_true', help='print the whole answer as JSON')
    parser.set_defaults(func=plan)


def plan(args: argparse.Namespace) -> int:
    """Call the service and print the answer; 1 on failure."""
    from gait_interfaces.srv import PlanGait

    response, code = ask_planner('plan', PlanGait, f'{args.planner}/plan_gait',
                                 PlanGait.Request(request=gait_request(args)), args.timeout,
                                 args.json)
    if code is not None:
        return code
    pred = response.prediction
    traj = response.trajectory
    duration = 0.0
    if traj.points:
        last = traj.points[-1].time_from_start
        duration = last.sec + last.nanosec * 1e-9
    print(response.message)
    print(f'trajectory: {len(traj.points)} knots over {duration:.3f} s, joints '
          f'{", ".join(traj.joint_names)}')
    print(f'gait type: {pred.gait_type}; min distance to singular set: '
          f'{pred.min_singular_distance:.4g}')
    for label, values in (('net per cycle', pred.net_displacement_per_cycle),
                          ('net', pred.net_displacement), ('I_GEO', pred.i_geo),
                          ('I_DYN', pred.i_dyn)):
        named = zip(pred.fiber_coordinates, values, strict=False)
        pairs = ', '.join(f'{c}={v:+.6f}' for c, v in named)
        print(f'{label:>14}: {pairs}')
    return 0
