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
import sys

from gait_mechanics.cli import dispatch

__all__ = ['COMMAND_MODULES', 'DASH_VALUE_OPTIONS', 'build_parser', 'main']

#: Modules of this package that define verbs, in the order ``gaitctl --help`` lists them.
COMMAND_MODULES: tuple[str, ...] = ('run', 'up', 'list', 'plan', 'execute', 'control', 'demo',
                                    'record', 'replay', 'bag', 'analyze', 'emulate')

#: Options whose value may start with '-': ``--direction -theta``, ``--expr -0.5*sin(t)``.
DASH_VALUE_OPTIONS = ('--direction', '--expr')


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every verb registered."""
    return dispatch.build_parser('gaitctl', 'Command line of the running gait suite.',
                                 __name__, COMMAND_MODULES)


def main(argv: list[str] | None = None) -> int:
    """Run gaitctl; return the exit code (2 for usage errors)."""
    return dispatch.run(build_parser(), argv, DASH_VALUE_OPTIONS)


if __name__ == '__main__':
    sys.exit(main())
