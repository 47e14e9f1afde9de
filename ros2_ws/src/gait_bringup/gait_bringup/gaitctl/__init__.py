"""
gaitctl: the command line of the running gait suite.

These machines lack the ``ros2`` command line, so ``gaitctl`` provides the verbs a user
needs (``run``, ``up``, ``list``, ``plan``, ``execute``, ``stop``, ``record``, ``replay``,
``analyze``, ...). Each verb lives in its own module of this package, which exposes
``register(subparsers)``; the module adds its sub-parser and sets ``func`` to a callable
taking the parsed arguments and returning the process exit code.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import sys

__all__ = ['COMMAND_MODULES', 'build_parser', 'main']

#: Modules of this package that define verbs, in the order ``gaitctl --help`` lists them.
COMMAND_MODULES: tuple[str, ...] = ('run', 'up', 'list', 'plan', 'execute', 'control', 'demo',
                                    'record', 'replay', 'bag', 'analyze', 'emulate')


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every verb registered."""
    parser = argparse.ArgumentParser(
        prog='gaitctl', description='Command line of the running gait suite.')
    sub = parser.add_subparsers(dest='verb', metavar='VERB')
    sub.required = True
    for name in COMMAND_MODULES:
        module = importlib.import_module(f'{__name__}.{name}')
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run gaitctl; return the exit code (2 for usage errors)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `gaitctl bag info DIR | head`: the reader left, not an error
        with contextlib.suppress(OSError):
            sys.stdout = open(os.devnull, 'w')  # noqa: SIM115 (no flush error at exit)
        return 0


if __name__ == '__main__':
    sys.exit(main())
