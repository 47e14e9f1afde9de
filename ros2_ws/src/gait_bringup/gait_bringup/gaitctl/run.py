"""``gaitctl run PKG EXECUTABLE [ARGS ...]``: start an installed node, as ``ros2 run`` does."""

from __future__ import annotations

import argparse
import os
import sys

from gait_bringup.gaitctl._ros import find_executable, GaitctlError

__all__ = ['register', 'run']


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``run`` verb."""
    parser = subparsers.add_parser(
        'run', help='run an installed executable of a package (like ros2 run)',
        description='Replace this process with the installed executable lib/PKG/EXECUTABLE, '
                    'passing every further argument (e.g. --ros-args -p rate_hz:=200).')
    parser.add_argument('package')
    parser.add_argument('executable')
    parser.add_argument('args', nargs=argparse.REMAINDER,
                        help='arguments for the executable (--ros-args ...)')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Exec the executable; return 1 with a message if it cannot be found."""
    try:
        path = find_executable(args.package, args.executable)
    except GaitctlError as exc:
        print(f'gaitctl run: {exc}', file=sys.stderr)
        return 1
    argv = [str(path), *args.args]
    sys.stdout.flush()
    sys.stderr.flush()
    if os.access(path, os.X_OK):
        os.execv(str(path), argv)
    os.execv(sys.executable, [sys.executable, *argv])
    return 0  # pragma: no cover - exec does not return
