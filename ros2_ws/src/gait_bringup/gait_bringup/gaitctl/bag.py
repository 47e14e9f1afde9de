"""``gaitctl bag info DIR`` and ``gaitctl bag recover DIR``: inspect and repair bags."""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

__all__ = ['bag_info', 'bag_recover', 'register']


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``bag`` verb with its ``info`` and ``recover`` sub-verbs."""
    parser = subparsers.add_parser(
        'bag', help='inspect (info) or repair (recover) a rosbag2 bag',
        description='Bag tools: info prints what ros2 bag info prints; recover rebuilds '
                    'metadata.yaml from the files present and repairs a truncated last file.')
    sub = parser.add_subparsers(dest='bag_verb', metavar='SUBVERB')
    sub.required = True
    info = sub.add_parser('info', help='print what ros2 bag info prints')
    info.add_argument('bag', type=Path, metavar='DIR')
    info.add_argument('--custom-data', action='store_true',
                      help='also list the experiment context (custom_data)')
    info.set_defaults(func=bag_info)
    recover = sub.add_parser('recover', help='repair a bag after an interrupted recording')
    recover.add_argument('bag', type=Path, metavar='DIR')
    recover.set_defaults(func=bag_recover)


def bag_info(args: argparse.Namespace) -> int:
    """Print the bag's description; 1 when it is not a bag."""
    from gait_experiments.bag import BagError, format_info

    try:
        print(format_info(args.bag, custom_data=args.custom_data))
    except BagError as err:
        print(f'gaitctl bag info: {err}', file=sys.stderr)
        return 1
    return 0


def bag_recover(args: argparse.Namespace) -> int:
    """Recover the bag and print what was done; 1 when nothing could be recovered."""
    from gait_experiments.bag import BagError, recover_bag

    try:
        report = recover_bag(args.bag)
    except BagError as err:
        print(f'gaitctl bag recover: {err}', file=sys.stderr)
        return 1
    print(report.summary())
    return 0 if report.files else 1
