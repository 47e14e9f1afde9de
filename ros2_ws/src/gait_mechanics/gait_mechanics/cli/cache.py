"""``gaitplan cache [--warm]``: where the compiled evaluators live; compile them all now."""

from __future__ import annotations

import argparse
import sys
import time

from gait_mechanics.cache import default_cache_dir
from gait_mechanics.catalog import available_system_ids
from gait_mechanics.errors import ModelError

__all__ = ['register']


def _run(args: argparse.Namespace) -> int:
    from gait_mechanics.model import load_model

    cache_dir = default_cache_dir()
    if not args.warm:
        entries = sorted(cache_dir.glob('*.py')) if cache_dir.is_dir() else []
        print(f'cache {cache_dir}: {len(entries)} compiled model(s)')
        for entry in entries:
            print(f'  {entry.name}')
        return 0
    total = time.perf_counter()
    for sid in available_system_ids():
        start = time.perf_counter()
        try:
            load_model(sid)
        except ModelError as exc:
            print(f'error: {sid}: {exc}', file=sys.stderr)
            return 1
        took = time.perf_counter() - start
        if not args.quiet or took > 0.5:
            print(f'  {sid:<16} {took:6.2f} s')
    if not args.quiet:
        print(f'cache {cache_dir}: every catalog system compiled in '
              f'{time.perf_counter() - total:.2f} s')
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``cache`` verb."""
    parser = subparsers.add_parser(
        'cache', help='show the compiled-model cache; --warm compiles every catalog system',
        description='The compiled evaluators are cached on disk, keyed by a hash of the '
                    'description and the code version ($GAIT_PLANNER_CACHE, else '
                    '$XDG_CACHE_HOME/gait_planner). --warm derives and compiles every '
                    'catalog system now, so that nodes start without deriving.')
    parser.add_argument('--warm', action='store_true', help='compile every catalog system')
    parser.add_argument('--quiet', action='store_true',
                        help='with --warm: print only systems that had to be derived')
    parser.set_defaults(func=_run)
