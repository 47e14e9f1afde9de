"""
The verb dispatcher shared by ``gaitplan`` and ``gaitctl``.

Each verb lives in a module exposing ``register(subparsers)``, which adds its sub-parser and
sets ``func`` to a callable taking the parsed arguments and returning the exit code.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
import contextlib
import importlib
import os
import sys

__all__ = ['build_parser', 'join_dash_values', 'run']


def build_parser(prog: str, description: str, package: str,
                 modules: Sequence[str]) -> argparse.ArgumentParser:
    """Return a parser with the verbs of ``package.<module>`` for each module, in order."""
    parser = argparse.ArgumentParser(prog=prog, description=description)
    sub = parser.add_subparsers(dest='verb', metavar='VERB')
    sub.required = True
    for name in modules:
        importlib.import_module(f'{package}.{name}').register(sub)
    return parser


def join_dash_values(argv: Sequence[str], options: Sequence[str]) -> list[str]:
    """
    Return ``argv`` with ``OPT VALUE`` joined to ``OPT=VALUE`` where VALUE starts with '-'.

    argparse takes ``--direction -x`` or ``--expr -0.5*sin(t)`` for two options; the joined
    form is unambiguous. Only the given options are joined, and never before ``--x`` values.
    """
    out: list[str] = []
    i = 0
    while i < len(argv):
        arg = argv[i]
        if arg in options and i + 1 < len(argv) and argv[i + 1].startswith('-') \
                and not argv[i + 1].startswith('--'):
            out.append(f'{arg}={argv[i + 1]}')
            i += 2
            continue
        out.append(arg)
        i += 1
    return out


def run(parser: argparse.ArgumentParser, argv: Sequence[str] | None,
        dash_value_options: Sequence[str] = ()) -> int:
    """Parse ``argv`` (default: the process arguments), run the verb, return the exit code."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(join_dash_values(args_list, dash_value_options))
    except SystemExit as exc:  # argparse: 2 for usage errors, 0 for --help
        return int(exc.code or 0)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `... | head`: the reader left, not an error
        with contextlib.suppress(OSError):
            sys.stdout = open(os.devnull, 'w')  # noqa: SIM115 (no flush error at exit)
        return 0
