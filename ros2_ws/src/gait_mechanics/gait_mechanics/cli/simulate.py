"""
``gaitplan simulate SYSTEM (GAIT | --expr E1 --expr E2 ...) [options]``: net motion of a gait.

Starts at the identity at rest; ``--method reduced`` integrates the reconstruction and momentum
equations on the group, ``--method full`` the full constrained Lagrange-d'Alembert equations.
With ``--json`` prints one object with the keys system, gait, cycles, method,
fiber_coordinates, net, net_matrix, per_cycle, zeta, I_geo, I_dyn, rho_final, gait_type,
min_singular_distance. A run longer than a second or two shows its progress on stderr.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any, TextIO

import numpy as np

from gait_mechanics.cli.gait_common import (
    add_gait_arguments, add_model_arguments, guarded, load, print_json, resolve_gait,
)

__all__ = ['ProgressLine', 'register']


class ProgressLine:
    """
    Show how far a long simulation is, on stderr (stdout keeps only the result).

    Nothing is shown during the first ``delay`` seconds, so short runs stay quiet; then one
    update at most every ``interval`` seconds: a line rewritten in place on a terminal, else a
    new line.
    """

    #: Seconds before the first update, and between updates.
    delay = 1.5
    interval = 1.0

    def __init__(self, stream: TextIO | None = None) -> None:
        """Start the clock; write to ``stream`` (default: sys.stderr)."""
        self.stream = stream if stream is not None else sys.stderr
        self.start = time.monotonic()
        self.last = -float('inf')
        self.shown = False
        self.tty = bool(getattr(self.stream, 'isatty', lambda: False)())

    def __call__(self, stage: str, fraction: float | None) -> None:
        """Report ``fraction`` (or None) of ``stage`` done."""
        now = time.monotonic()
        if now - self.start < self.delay or now - self.last < self.interval:
            return
        self.last = now
        done = '' if fraction is None else f' {100.0 * fraction:3.0f} %'
        text = f'simulate: {stage}{done}, {now - self.start:.0f} s'
        self.stream.write(f'\r{text:<60}' if self.tty else text + '\n')
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        """End the in-place line (if one was shown)."""
        if self.shown and self.tty:
            self.stream.write('\n')
            self.stream.flush()


@guarded
def _run(args: argparse.Namespace) -> int:
    from gait_mechanics.simulate import simulate

    model = load(args)
    gait = resolve_gait(args, model)
    progress = ProgressLine()
    try:
        result = simulate(model, gait, cycles=args.cycles, method=args.method,
                          progress=progress)
    finally:
        progress.close()
    if args.json:
        print_json(result.to_json())
        return 0
    coords = result.fiber_coordinates

    def fmt(v: np.ndarray) -> str:
        return ', '.join(f'{c}={x:+.6g}' for c, x in zip(coords, v, strict=True))

    print(f'{result.system} {result.gait}: {result.cycles} cycle(s), {result.method}, '
          f'{result.gait_type}')
    print(f'  net    {fmt(result.net)}')
    print(f'  zeta   {fmt(result.zeta)}')
    print(f'  I_geo  {fmt(result.I_geo)}')
    print(f'  I_dyn  {fmt(result.I_dyn)}')
    if result.rho_final is not None:
        print(f'  rho_final {np.ravel(result.rho_final).tolist()}')
    if result.min_singular_distance is not None:
        print(f'  min singular distance {result.min_singular_distance:.4g}')
    return 0


def register(subparsers: Any) -> None:
    """Add the ``simulate`` verb."""
    parser = subparsers.add_parser('simulate', help='simulate a gait and report net motion',
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    add_model_arguments(parser)
    add_gait_arguments(parser, positional=True)
    parser.add_argument('--cycles', type=int, default=1, metavar='N', help='number of cycles')
    parser.add_argument('--method', choices=('reduced', 'full'), default='reduced')
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.set_defaults(func=_run)
