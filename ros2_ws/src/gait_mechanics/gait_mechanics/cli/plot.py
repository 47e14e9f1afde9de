"""
``gaitplan plot SYSTEM --what height|gamma|connection|path [--gait G | --expr ...] --out F``.

height/gamma: contour maps over the base space with the gait and its enclosed regions shaded
by the sign of their contribution; connection: the components of A; path: the robot's bodies
in the plane at intervals along ``--cycles`` cycles.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gait_mechanics.cli.gait_common import (
    add_gait_arguments, add_model_arguments, guarded, load, resolve_gait,
)
from gait_mechanics.errors import GaitError

__all__ = ['register']


@guarded
def _run(args: argparse.Namespace) -> int:
    from gait_mechanics import plotting

    out = Path(args.out)
    if out.suffix.lower() not in ('.png', '.svg'):
        raise GaitError(f'--out must end in .png or .svg, got {args.out!r}.')
    model = load(args)
    gait = None
    if args.gait or args.expr:
        gait = resolve_gait(args, model)
    if args.what in ('height', 'gamma'):
        plotting.plot_functions(model, [gait] if gait else [], out, what=args.what,
                                title=f'{model.system_id} {gait.name if gait else ""}')
    elif args.what == 'connection':
        plotting.plot_connection(model, out)
    else:
        if gait is None:
            raise GaitError('--what path needs a gait (--gait or --expr).')
        from gait_mechanics.simulate import simulate
        result = simulate(model, gait, cycles=args.cycles)
        plotting.plot_path(model, result, out)
    print(out)
    return 0


def register(subparsers: Any) -> None:
    """Add the ``plot`` verb."""
    parser = subparsers.add_parser('plot', help='draw height/gamma maps, A, or body paths',
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    add_model_arguments(parser)
    parser.add_argument('--what', choices=('height', 'gamma', 'connection', 'path'),
                        default='height')
    add_gait_arguments(parser, positional=False)
    parser.add_argument('--cycles', type=int, default=1, metavar='N')
    parser.add_argument('--out', required=True, metavar='FILE', help='output .png or .svg')
    parser.set_defaults(func=_run)
