"""``gaitctl replay DIR``: republish a bag with its recorded timing (as ``ros2 bag play``)."""

from __future__ import annotations

import argparse
from pathlib import Path
import signal
import sys
import threading

from gait_bringup.gaitctl._args import non_negative_seconds, topic_name

__all__ = ['register', 'replay']


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``replay`` verb."""
    parser = subparsers.add_parser(
        'replay', help='replay a bag with its recorded timing',
        description='Republish the messages of a rosbag2 bag at their recorded times '
                    '(absolute deadlines scaled by --rate), with the recorded QoS. Replaying '
                    '/joint_commands into a bridge re-runs an experiment.')
    parser.add_argument('bag', type=Path, metavar='DIR', help='bag directory')
    parser.add_argument('-r', '--rate', type=float, default=1.0,
                        help='speed factor (0.001 to 1000)')
    parser.add_argument('--topics', nargs='+', default=None, metavar='TOPIC', type=topic_name,
                        help='replay only these topics')
    parser.add_argument('--remap', nargs='+', default=[], metavar='FROM:=TO',
                        help='publish a recorded topic under another name')
    parser.add_argument('-l', '--loop', action='store_true', help='replay until Ctrl-C')
    parser.add_argument('--start', type=non_negative_seconds, default=0.0, metavar='S',
                        help='skip the first S seconds of the bag')
    parser.add_argument('--clock', nargs='?', type=float, const=100.0, default=None,
                        metavar='HZ', help='publish /clock with the bag time (default 100 Hz)')
    parser.add_argument('-d', '--delay', type=non_negative_seconds, default=0.5, metavar='S',
                        help='wait S seconds for discovery before the first message')
    parser.add_argument('--wait-for-subscribers', type=int, default=0, metavar='N',
                        help='first wait (up to 20 s) until every replayed topic has N '
                             'subscribers')
    parser.set_defaults(func=replay)


def replay(args: argparse.Namespace) -> int:
    """Replay the bag; 1 on a bad bag, 2 on a bad argument."""
    from gait_experiments.bag import BagError
    from gait_experiments.replay import check_settings, parse_remaps, Player, ReplaySettings

    try:  # the arguments first: a usage error, before any ROS context exists
        settings = ReplaySettings(
            bag=args.bag, rate=args.rate,
            topics=tuple(args.topics) if args.topics else None,
            remap=parse_remaps(args.remap), loop=args.loop, start=args.start,
            clock=args.clock is not None, clock_frequency=args.clock or 100.0,
            delay=args.delay, wait_for_subscribers=args.wait_for_subscribers)
        check_settings(settings)
    except BagError as err:
        print(f'gaitctl replay: {err}', file=sys.stderr)
        return 2
    import rclpy
    from rclpy.context import Context

    stop = threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *_: stop.set())
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('gaitctl_replay', context=context, enable_rosout=False,
                             start_parameter_services=False)
    try:
        player = Player(node, settings)
        try:
            stats = player.play(stop)
        except KeyboardInterrupt:
            return 130
        finally:
            player.close()
    except BagError as err:
        print(f'gaitctl replay: {err}', file=sys.stderr)
        return 1
    finally:
        signal.signal(signal.SIGTERM, previous)
        node.destroy_node()
        if context.ok():
            rclpy.shutdown(context=context)
    print(f'gaitctl replay: published {stats.published} messages ({stats.loops} pass(es)); '
          f'lateness p50 {stats.lateness_p50 * 1e3:.3f} ms, p99 {stats.lateness_p99 * 1e3:.3f} '
          f'ms', file=sys.stderr)
    if stats.skipped_topics:
        print(f'gaitctl replay: skipped {", ".join(stats.skipped_topics)} (types not '
              'installed)', file=sys.stderr)
    return 0
