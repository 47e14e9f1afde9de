"""
``gaitplan inspect SYSTEM --at V1,V2[,V3] [--param NAME=VALUE ...] [--json]``.

Print the reduced equations of a system at one shape: type, fiber, A (eqs. 4.7-4.11),
Gamma_bar and Sigma (eqs. 5.8-5.9), the integrating factor f (eq. 5.7) and the height
functions (eq. 6.6; all pairs for m = 3); with ``--metric`` also the dissipation metric M(r)
of a viscous system (power = r_dot^T M r_dot).  SYSTEM is an id (built-in or on
GAIT_SYSTEM_PATH) or a description file.  At a singular shape ``singular`` is true and the
matrices are null.  Bad input exits with code 2 and a one-line message.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

import numpy as np

from gait_mechanics.errors import ModelError

__all__ = ['inspect_record', 'parse_at', 'parse_params', 'register']


def parse_at(text: str, m: int, base: tuple[str, ...]) -> list[float]:
    """
    Return the shape given as ``V1,V2[,V3]``.

    :raises ModelError: wrong count, non-number or non-finite value (naming ``--at``).
    """
    parts = [p.strip() for p in text.split(',')]
    if len(parts) != m:
        raise ModelError(f'--at needs {m} comma-separated values ({",".join(base)}), got '
                         f'{text!r}.')
    values = []
    for part in parts:
        try:
            value = float(part)
        except ValueError:
            raise ModelError(f'--at value {part!r} is not a number (in {text!r}).') from None
        if not math.isfinite(value):
            raise ModelError(f'--at value {part!r} must be finite (in {text!r}).')
        values.append(value)
    return values


def parse_params(items: list[str] | None) -> dict[str, float]:
    """
    Return ``NAME=VALUE`` items as a dict.

    :raises ModelError: malformed item, non-number or non-finite value (naming ``--param``).
    """
    out: dict[str, float] = {}
    for item in items or []:
        name, sep, raw = item.partition('=')
        name = name.strip()
        if not sep or not name:
            raise ModelError(f'--param must be NAME=VALUE, got {item!r}.')
        try:
            value = float(raw)
        except ValueError:
            raise ModelError(f'--param {name} value {raw!r} is not a number.') from None
        if not math.isfinite(value):
            raise ModelError(f'--param {name} value {raw!r} must be finite.')
        out[name] = value
    return out


def _lst(value: np.ndarray | None) -> Any:
    return None if value is None else np.asarray(value, dtype=float).tolist()


def inspect_record(system: str, at: list[float], params: dict[str, float] | None = None,
                   parameter_set: str | None = None, *, metric: bool = False
                   ) -> dict[str, Any]:
    """
    Return the ``inspect --json`` object of ``system`` at shape ``at``.

    :param metric: add ``metric``, the dissipation metric M(r) (None unless viscous).
    :raises ModelError: unknown system or parameter, invalid value.
    """
    from gait_mechanics.registry import load_system

    model = load_system(system, params, parameter_set)
    r = np.asarray(at, dtype=float)
    singular = bool(model.is_singular(r))
    record: dict[str, Any] = {
        'system': model.system_id,
        'type': model.system_type,
        'fiber': model.group.name,
        'fiber_coordinates': list(model.fiber_coordinates),
        'base_coordinates': list(model.base_coordinates),
        'parameters': dict(model.parameters),
        'at': [float(v) for v in r],
        'singular': singular,
        'A': None, 'Gamma_bar': None, 'Sigma': None, 'integrating_factor': None,
        'height': None,
    }
    if metric:
        record['metric'] = None
    if singular:
        return record
    record['A'] = _lst(model.A(r))
    record['Gamma_bar'] = _lst(model.Gamma_bar(r))
    record['Sigma'] = _lst(model.Sigma(r))
    f = model.integrating_factor(r)
    record['integrating_factor'] = None if f is None else float(f)
    record['height'] = _lst(model.height(r))
    if metric:
        record['metric'] = _lst(model.metric(r))
    return record


def _fmt(value: Any) -> str:
    if value is None:
        return '-'
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return f'{float(arr): .6g}'
    return np.array2string(arr, precision=6, suppress_small=True, max_line_width=96)


def _print_table(rec: dict[str, Any]) -> None:
    print(f'system       {rec["system"]} ({rec["type"]}, fiber {rec["fiber"]} '
          f'{tuple(rec["fiber_coordinates"])})')
    params = ', '.join(f'{k}={v:g}' for k, v in rec['parameters'].items())
    pairs = zip(rec['base_coordinates'], rec['at'], strict=True)
    at = ', '.join(f'{n}={v:g}' for n, v in pairs)
    print(f'parameters   {params}')
    print(f'at           {at}')
    print(f'singular     {"yes" if rec["singular"] else "no"}')
    keys = ['A', 'Gamma_bar', 'Sigma', 'integrating_factor', 'height']
    for key in keys + (['metric'] if 'metric' in rec else []):
        text = _fmt(rec[key]).replace('\n', '\n' + ' ' * 13)
        print(f'{key:12s} {text}')


def _run(args: argparse.Namespace) -> int:
    try:
        params = parse_params(args.param)
        from gait_mechanics.registry import load_system

        model = load_system(args.system, params, args.parameter_set)
        at = parse_at(args.at, model.m, model.base_coordinates)
        rec = inspect_record(args.system, at, params, args.parameter_set, metric=args.metric)
    except ModelError as exc:
        print(f'error: {str(exc).splitlines()[0]}', file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(rec))
    else:
        _print_table(rec)
    return 0


def register(subparsers: Any) -> None:
    """Add the ``inspect`` verb."""
    parser = subparsers.add_parser('inspect', help='reduced equations of a system at a shape',
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('system', metavar='SYSTEM',
                        help='a system id (gaitplan systems) or a description file')
    parser.add_argument('--at', required=True, metavar='V1,V2[,V3]',
                        help='the shape (base variables, radians), comma-separated')
    parser.add_argument('--param', action='append', metavar='NAME=VALUE',
                        help='override a parameter (repeatable)')
    parser.add_argument('--parameter-set', metavar='NAME', default=None,
                        help='a named parameter set (e.g. ch8_robot)')
    parser.add_argument('--metric', action='store_true',
                        help='also print the dissipation metric M(r) (viscous systems)')
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.set_defaults(func=_run)
