"""
gaitplan: the command line of the mechanics core (no ROS needed).

Verbs: ``systems`` (the catalog and the description files on GAIT_SYSTEM_PATH), ``derive``
(validate and compile a description file), ``new`` (write a chain's description file),
``inspect`` (the reduced equations of a system at a shape), ``physics`` (a gait in MuJoCo
beside the prediction), and the gait verbs (``gaits``, ``simulate``, ``plot``, ``figures``,
``optimize``).
Each verb lives in its own module of this package, which exposes ``register(subparsers)``; the
module adds its sub-parser and sets ``func`` to a callable taking the parsed arguments and
returning the exit code.  Usage errors exit with code 2 and a one-line message.
"""

from __future__ import annotations

import argparse
import sys

from gait_mechanics.cli import dispatch

__all__ = ['COMMAND_MODULES', 'DASH_VALUE_OPTIONS', 'build_parser', 'main']

#: Modules of this package that define verbs, in the order ``gaitplan --help`` lists them.
COMMAND_MODULES: tuple[str, ...] = ('systems', 'derive', 'new', 'inspect', 'gaits', 'simulate',
                                    'physics', 'plot', 'figures', 'cache', 'optimize')

#: Options whose value may start with '-' (a negative number), e.g. ``--at -0.5,1``.
DASH_VALUE_OPTIONS = ('--at', '--expr', '--offset', '--phase', '--friction', '--direction')


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every verb registered."""
    return dispatch.build_parser('gaitplan', "Geometric mechanics of the dissertation's systems.",
                                 __name__, COMMAND_MODULES)


def main(argv: list[str] | None = None) -> int:
    """Run gaitplan; return the exit code (2 for usage errors)."""
    return dispatch.run(build_parser(), argv, DASH_VALUE_OPTIONS)


if __name__ == '__main__':
    sys.exit(main())
