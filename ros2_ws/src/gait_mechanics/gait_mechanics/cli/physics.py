"""
``gaitplan physics SYSTEM GAIT [--cycles N] [--friction MU] [--period S] [--json]``.

The gait in MuJoCo, beside the reduced prediction.

The MuJoCo model is generated from the system description (:mod:`gait_mechanics.physics`:
bodies, hinges, wheels as rolling bodies with friction, servo-driven shape joints); it starts
at the identity at rest, as ``gaitplan simulate``. With ``--json`` prints one object with the
keys system, gait, cycles, fiber_coordinates, net (MuJoCo, body frame of the description,
from the identity), predicted (the reduced prediction), com_drift (largest distance the
centre of mass moved, for systems without wheels or pivot; else null), timestep, period,
friction, per_cycle, max_tracking_error, rho_error and rho_max (mixed systems: the largest
|rho| difference, rho from MuJoCo's body velocity by eq. 5.9, and the largest predicted |rho|),
real_time_factor. ``--write-mjcf FILE`` writes the
generated model for MuJoCo's own viewer (``python -m mujoco.viewer --mjcf FILE``). Needs the
optional mujoco package (``pip install 'gait_mechanics[physics]'``).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from gait_mechanics.cli.gait_common import (
    add_gait_arguments, add_model_arguments, guarded, parse_params, print_json, resolve_gait,
)
from gait_mechanics.errors import GaitError

__all__ = ['register']


@guarded
def _run(args: argparse.Namespace) -> int:
    from gait_mechanics.physics import build_physics_model, run_physics

    params = parse_params(getattr(args, 'param', None)) or None
    gait = resolve_gait(args, None)
    pm = build_physics_model(args.system, params, args.parameter_set, friction=args.friction,
                             timestep=args.timestep)
    if args.write_mjcf:
        try:
            Path(args.write_mjcf).write_text(pm.xml, encoding='utf-8')
        except OSError as exc:
            raise GaitError(f'--write-mjcf: cannot write {args.write_mjcf}: '
                            f'{exc.strerror or exc}.') from None
    result = run_physics(args.system, gait, args.cycles, params=params,
                         parameter_set=args.parameter_set, physics=pm)
    if args.json:
        print_json(result.to_json())
        return 0
    coords = result.fiber_coordinates

    def fmt(v: np.ndarray) -> str:
        return ', '.join(f'{c}={x:+.6g}' for c, x in zip(coords, v, strict=True))

    fr = '' if result.friction is None else f', friction {result.friction:g}'
    print(f'{result.system} {result.gait}: {result.cycles} cycle(s) of {result.period:.4g} s '
          f'in MuJoCo (step {result.timestep:g} s{fr})')
    print(f'  net        {fmt(result.net)}')
    print(f'  predicted  {fmt(result.predicted)}')
    if result.com_drift is not None:
        print(f'  com drift  {result.com_drift:.3g}')
    if result.rho_error is not None:
        print(f'  rho        largest |MuJoCo - predicted| {result.rho_error:.3g} '
              f'(largest |rho| {result.rho_max:.3g})')
    print(f'  tracking   {result.max_tracking_error:.3g} rad (largest shape error)')
    return 0


def register(subparsers: Any) -> None:
    """Add the ``physics`` verb."""
    parser = subparsers.add_parser('physics', help='run a gait in MuJoCo beside the prediction',
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    add_model_arguments(parser)
    add_gait_arguments(parser, positional=True)
    parser.add_argument('--cycles', type=int, default=1, metavar='N', help='number of cycles')
    parser.add_argument('--friction', type=float, default=10.0, metavar='MU',
                        help='Coulomb friction of wheels and floor (default 10: near no-slip)')
    parser.add_argument('--timestep', type=float, default=1e-3, metavar='S',
                        help='physics step in seconds (default 0.001)')
    parser.add_argument('--write-mjcf', default=None, metavar='FILE',
                        help='write the generated MuJoCo model (MJCF) to FILE')
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.set_defaults(func=_run)
