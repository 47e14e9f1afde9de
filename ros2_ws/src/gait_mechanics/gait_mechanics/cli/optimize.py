"""
``gaitplan optimize SYSTEM --direction D [options]``: a Fourier gait optimised (exact gradients).

Maximises the net motion per cycle along D (a fiber coordinate such as x, -theta, or l
comma-separated numbers) with the motion in the other directions held to zero
(``--objective displacement``), that motion per unit gait length (``efficiency``) or per
second (``speed``, systems with momentum), under the system's joint limits, a margin from the
singular set and a gait-length bound (``--length``, Section 9.5; default the start gait's
length). ``--start GAIT`` picks the library gait to start from (default: the one moving most
along D). Progress on stderr; ``--json`` prints one object with the keys system, direction,
objective, value, net, length, expressions (one per base variable, in t over [0, 2*pi), for
``gaitplan simulate --expr``), coefficients, kkt_residual, iterations, seconds and more;
``--out FILE`` writes the same object to FILE.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
from typing import Any

from gait_mechanics.cli.gait_common import (
    add_model_arguments, fail, guarded, parse_params, print_json,
)

__all__ = ['register']


@guarded
def _run(args: argparse.Namespace) -> int:
    import math

    from gait_mechanics.optimize import optimize

    def progress(line: str) -> None:
        print(f'optimize: {line}', file=sys.stderr, flush=True)

    result = optimize(args.system, args.direction, objective=args.objective,
                      length=args.length, order=args.order, start=args.start,
                      period=args.period if args.period is not None else 2 * math.pi,
                      coordinates=args.coordinates, params=parse_params(args.param) or None,
                      parameter_set=args.parameter_set, metric=args.metric,
                      margin=args.margin, steps=args.steps, progress=progress)
    obj = result.to_json()
    if args.out is not None:
        try:
            Path(args.out).write_text(json.dumps(obj, indent=2) + '\n', encoding='utf-8')
        except OSError as err:
            return fail(f'cannot write {args.out!r}: {err.strerror or type(err).__name__}.')
    if args.json:
        print_json(obj)
        return 0
    coords = result.fiber_coordinates
    net = ', '.join(f'{c}={v:+.6g}' for c, v in zip(coords, result.net, strict=True))
    print(f'{result.system} {result.objective} along {result.direction}: {result.value:.6g} '
          f'(start {result.start}: {result.start_value:.6g})')
    print(f'  net    {net} (objective integration differs by '
          f'{result.discretisation_error:.1e})')
    print(f'  length {result.length:.6g} ({result.metric}; bound {result.length_bound})')
    print(f'  kkt residual {result.kkt_residual:.2e}, {result.iterations} iterations, '
          f'{result.seconds:.1f} s, {result.message}')
    for name, text in zip(result.base_coordinates, result.expressions, strict=True):
        print(f'  {name}(t) = {text}')
    return 0


def register(subparsers: Any) -> None:
    """Add the ``optimize`` verb."""
    parser = subparsers.add_parser('optimize', help='optimise a gait with exact gradients',
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    add_model_arguments(parser)
    parser.add_argument('--direction', required=True, metavar='D',
                        help='fiber coordinate (x, -theta, ...) or l comma-separated numbers')
    parser.add_argument('--objective', choices=('displacement', 'efficiency', 'speed'),
                        default='displacement')
    parser.add_argument('--length', type=float, default=None, metavar='L',
                        help='gait-length bound (default: the start gait\'s length)')
    parser.add_argument('--order', type=int, default=4, metavar='N',
                        help='Fourier order per base variable (default 4)')
    parser.add_argument('--start', default=None, metavar='GAIT', help='library gait to start from')
    parser.add_argument('--period', type=float, default=None, metavar='S',
                        help='seconds per cycle (default 2*pi)')
    parser.add_argument('--coordinates', choices=('body',), default='body',
                        help="body frame of the net motion (only the thesis' 'body')")
    parser.add_argument('--metric', choices=('kinetic', 'euclidean'), default='kinetic',
                        help='shape metric of the gait length (default kinetic)')
    parser.add_argument('--margin', type=float, default=5e-2, metavar='M',
                        help='minimum |singular value| along the gait (default 0.05)')
    parser.add_argument('--steps', type=int, default=128, metavar='K',
                        help='Runge-Kutta steps per cycle of the objective (default 128)')
    parser.add_argument('--out', default=None, metavar='FILE', help='write the JSON object here')
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.set_defaults(func=_run)
