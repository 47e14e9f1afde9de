"""``gaitctl record``: record the suite's topics into a crash-safe rosbag2 bag (MCAP, v9)."""

from __future__ import annotations

import argparse
from pathlib import Path
import signal
import sys
import threading

from gait_bringup.gaitctl._args import seconds, topic_name

__all__ = ['parse_context', 'record', 'register']


def parse_context(items: list[str]) -> dict[str, str]:
    """
    Parse ``KEY=VALUE`` context entries for the bag's custom_data.

    :raises ValueError: When an item has no ``=`` or an empty key.
    """
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition('=')
        if not sep or not key.strip():
            raise ValueError(f'--context {item!r} is not of the form KEY=VALUE.')
        out[key.strip()] = value
    return out


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``record`` verb."""
    parser = subparsers.add_parser(
        'record', help='record the suite topics into a rosbag2 bag (MCAP, v9)',
        description='Record topics into a rosbag2 bag (as ros2 bag record -s mcap), split '
                    'into files of at most --max-split-duration seconds so that a crash loses '
                    'at most the last one (then run gaitctl bag recover). Ctrl-C finishes.')
    parser.add_argument('topics', nargs='*', metavar='TOPIC', type=topic_name,
                        help='topics to record (default: the suite topics)')
    parser.add_argument('--topics', dest='topics_opt', nargs='+', default=None,
                        type=topic_name, metavar='TOPIC', help='same as the positional topics')
    parser.add_argument('-a', '--all', action='store_true', help='record every topic')
    parser.add_argument('-o', '--out', type=Path, default=None, metavar='DIR',
                        help='bag directory to create (default rosbag2_YYYY_MM_DD-HH_MM_SS)')
    parser.add_argument('--max-split-duration', type=seconds, default=1.0, metavar='S',
                        help='longest span of one bag file in seconds (default 1)')
    parser.add_argument('--duration', type=seconds, default=None, metavar='S',
                        help='stop after S seconds (default: until Ctrl-C)')
    parser.add_argument('--robot-config', type=Path, default=None, metavar='FILE',
                        help='robot configuration file stored in the bag custom_data')
    parser.add_argument('--context', action='append', default=[], metavar='KEY=VALUE',
                        help='experiment context entry for custom_data (repeatable)')
    parser.add_argument('--context-file', type=Path, default=None, metavar='FILE',
                        help='YAML mapping of context entries for custom_data')
    parser.set_defaults(func=record)


class _AnnounceWhenOpen(threading.Event):
    """The ``ready`` event of run_recorder: say where it records once the bag is open."""

    def __init__(self, output: Path) -> None:
        super().__init__()
        self.output = output

    def set(self) -> None:
        """Announce the recording (the bag exists now), then set the event."""
        print(f'gaitctl record: recording into {self.output} (Ctrl-C to stop)', file=sys.stderr)
        super().set()


def record(args: argparse.Namespace) -> int:
    """Record until Ctrl-C, SIGTERM or --duration; 1 when the bag fails, 2 on bad arguments."""
    from gait_experiments.bag import BagError
    from gait_experiments.recorder import (
        DEFAULT_TOPICS, default_bag_name, RecorderSettings, run_recorder)
    from gait_experiments.recorder_node import load_context_file

    topics = tuple(args.topics or []) + tuple(args.topics_opt or [])
    try:
        context = load_context_file(args.context_file) if args.context_file else {}
        context.update(parse_context(args.context))
    except (BagError, ValueError) as err:  # the arguments: a usage error
        print(f'gaitctl record: {str(err).splitlines()[0]}', file=sys.stderr)
        return 2
    try:
        settings = RecorderSettings(
            output=args.out or Path(default_bag_name()), topics=topics or DEFAULT_TOPICS,
            all_topics=args.all, max_split_duration=args.max_split_duration,
            custom_data=context, robot_config=args.robot_config)
        stop = threading.Event()
        previous = {sig: signal.signal(sig, lambda *_: stop.set())
                    for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            result = run_recorder(settings, duration=args.duration, stop=stop,
                                  ready=_AnnounceWhenOpen(settings.output))
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
    except (BagError, ValueError) as err:
        print(f'gaitctl record: {err}', file=sys.stderr)
        return 1
    if result.error:
        print(f'gaitctl record: {result.error}', file=sys.stderr)
        return 1
    print(f'gaitctl record: {result.message_count} messages on {len(result.topics)} topic(s) '
          f'written to {result.path}', file=sys.stderr)
    return 0
