"""Shared helpers of the gait verbs of ``gaitplan`` (gaits, simulate, plot, figures, docs)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
import functools
import json
import math
import sys
from typing import Any

from gait_mechanics.errors import GaitError, ModelError

__all__ = [
    'add_gait_arguments',
    'add_model_arguments',
    'fail',
    'guarded',
    'load',
    'parse_params',
    'print_json',
    'resolve_gait',
]


def fail(message: str) -> int:
    """Print ``error: message`` (first line only unless it carries a caret) and return 2."""
    text = str(message).rstrip()
    if '\n' in text and '^' not in text:
        text = text.splitlines()[0]
    print(f'error: {text}', file=sys.stderr)
    return 2


def guarded(func: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """Wrap a verb so that GaitError/ModelError become exit code 2 with a one-line message."""
    @functools.wraps(func)
    def run(args: argparse.Namespace) -> int:
        try:
            return func(args)
        except (GaitError, ModelError) as exc:
            return fail(str(exc))
    return run


def parse_params(items: list[str] | None) -> dict[str, float]:
    """
    Parse ``NAME=VALUE`` strings.

    :raises GaitError: on a malformed item or a non-finite value.
    """
    out: dict[str, float] = {}
    for item in items or []:
        name, sep, value = item.partition('=')
        if not sep or not name.strip():
            raise GaitError(f'--param must look like NAME=VALUE, got {item!r}.')
        try:
            number = float(value)
        except ValueError:
            raise GaitError(f'--param {name}: value must be a number, got {value!r}.') from None
        if not math.isfinite(number):
            raise GaitError(f'--param {name}: value must be finite, got {value!r}.')
        out[name.strip()] = number
    return out


def add_model_arguments(parser: argparse.ArgumentParser) -> None:
    """Add SYSTEM, --param and --parameter-set."""
    parser.add_argument('system', metavar='SYSTEM',
                        help='system id (built-in or on GAIT_SYSTEM_PATH) or description file')
    parser.add_argument('--param', action='append', metavar='NAME=VALUE',
                        help='override a model parameter (repeatable)')
    parser.add_argument('--parameter-set', default=None, metavar='SET',
                        help='named parameter set of the system (e.g. ch8_robot)')


def add_gait_arguments(parser: argparse.ArgumentParser, *, positional: bool) -> None:
    """Add the gait selection: a library name (positional or --gait) or --expr ..."""
    if positional:
        parser.add_argument('gait', nargs='?', metavar='GAIT', help='library gait name')
    else:
        parser.add_argument('--gait', default=None, metavar='GAIT', help='library gait name')
    parser.add_argument('--expr', action='append', metavar='E',
                        help='gait expression in t, once per base variable, in order')
    parser.add_argument('--period', type=float, default=None, metavar='S',
                        help='seconds per cycle (default 2*pi)')


def load(args: argparse.Namespace) -> Any:
    """Return the CompiledModel for the parsed arguments."""
    from gait_mechanics.registry import load_system

    params = parse_params(getattr(args, 'param', None))
    return load_system(args.system, params or None, getattr(args, 'parameter_set', None))


def resolve_gait(args: argparse.Namespace, model: Any) -> Any:
    """
    Return the gait chosen by the arguments (library name or expressions).

    :raises GaitError: for none or both given, an unknown gait, or bad expressions.
    """
    from gait_mechanics.gaits import expression_gait, get_gait
    from gait_mechanics.gaits.base import check_period

    name = getattr(args, 'gait', None)
    exprs = getattr(args, 'expr', None)
    if name and exprs:
        raise GaitError('give either a library gait or --expr, not both.')
    if not name and not exprs:
        raise GaitError('give a library gait name or one --expr per base variable.')
    if exprs:
        gait = expression_gait(args.system, exprs, params=parse_params(getattr(args, 'param',
                                                                               None)),
                               parameter_set=getattr(args, 'parameter_set', None),
                               name='expr')
    else:
        gait = get_gait(args.system, name)
    period = getattr(args, 'period', None)
    if period is not None:
        gait = gait.with_(period=check_period(period, '--period'))
    return gait


def print_json(obj: Any) -> None:
    """Print ``obj`` as JSON (finite floats only; inf/nan become null)."""
    def clean(v: Any) -> Any:
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v
    print(json.dumps(clean(obj), indent=2))
