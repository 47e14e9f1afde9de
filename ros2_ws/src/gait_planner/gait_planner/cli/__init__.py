"""
gaitplan: the command line of the mechanics core (no ROS needed).

Verbs: ``systems`` (the catalog), ``inspect`` (the reduced equations of a system at a shape),
and the gait verbs (``gaits``, ``simulate``, ``plot``, ``figures``).  Each verb lives in its
own module of this package, which exposes ``register(subparsers)``; the module adds its
sub-parser and sets ``func`` to a callable taking the parsed arguments and returning the exit
code.  Usage errors exit with code 2 and a one-line message.
"""

from __future__ import annotations

import argparse
import importlib
import sys

__all__ = ['COMMAND_MODULES', 'build_parser', 'main']

#: Modules of this package that define verbs, in the order ``gaitplan --help`` lists them.
COMMAND_MODULES: tuple[str, ...] = ('systems', 'inspect', 'gaits', 'simulate', 'plot', 'figures',
                                    'cache')

#: Options whose value may start with '-' (a negative number), e.g. ``--at -0.5,1``.
_VALUE_OPTIONS = ('--at', '--expr', '--offset', '--phase')


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every verb registered."""
    parser = argparse.ArgumentParser(
        prog='gaitplan', description='Geometric mechanics of the dissertation\'s systems.')
    sub = parser.add_subparsers(dest='verb', metavar='VERB')
    sub.required = True
    for name in COMMAND_MODULES:
        module = importlib.import_module(f'{__name__}.{name}')
        module.register(sub)
    return parser


def _join_negative_values(argv: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(argv):
        arg = argv[i]
        if arg in _VALUE_OPTIONS and i + 1 < len(argv) and argv[i + 1].startswith('-') \
                and not argv[i + 1].startswith('--'):
            out.append(f'{arg}={argv[i + 1]}')
            i += 2
            continue
        out.append(arg)
        i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    """Run gaitplan; return the exit code (2 for usage errors)."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(_join_negative_values(args_list))
    except SystemExit as exc:  # argparse: 2 for usage errors, 0 for --help
        return int(exc.code or 0)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 0


if __name__ == '__main__':
    sys.exit(main())
