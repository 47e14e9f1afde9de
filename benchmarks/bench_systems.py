"""
Benchmark of the derivation of generated N-link chains: cold time per N, kind and route.

Run: ``scripts/env python benchmarks/bench_systems.py [--max-links 7] [--symbolic-max 4]``.
For N = 3..max-links and each kind (floating, wheeled, viscous) the chain of
``gaitplan new chain`` is compiled into a fresh cache by the numeric route (a vectorised
linear solve per shape) and, up to ``--symbolic-max`` links, by the symbolic route
(gait_mechanics.reduction); where both run, the largest difference of A and of the height
functions at 200 random shapes (relative to max(1, |value|), off the singular set) is printed
next to the times.  The 'auto' route takes the
numeric one for viscous systems and for more than
``gait_mechanics.numeric_route.SYMBOLIC_MAX_BASE`` base variables.
No timing is asserted anywhere; this only prints.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--max-links', type=int, default=7)
    parser.add_argument('--symbolic-max', type=int, default=4)
    parser.add_argument('--kinds', default='floating,wheeled,viscous')
    args = parser.parse_args()
    os.environ['GAIT_PLANNER_CACHE'] = tempfile.mkdtemp(prefix='bench_systems_')
    from gait_mechanics.chains import chain_text
    from gait_mechanics.description_file import description_from_data
    from gait_mechanics.model import compile_description
    from gait_mechanics.safe_yaml import parse_located

    print(f'{"kind":9s} {"N":>2s} {"numeric s":>10s} {"symbolic s":>11s} {"rel dA":>10s} '
          f'{"rel dF":>10s}')
    for kind in args.kinds.split(','):
        for n in range(3, args.max_links + 1):
            text = chain_text(n, kind)
            desc = description_from_data(*parse_located(text, f'{kind}{n}.yaml'))
            t0 = time.perf_counter()
            num = compile_description(desc, route='numeric')
            t_num = time.perf_counter() - t0
            sym_s, dA, dF = '-', '-', '-'
            if n <= args.symbolic_max:
                t0 = time.perf_counter()
                sym = compile_description(desc, route='symbolic')
                sym_s = f'{time.perf_counter() - t0:.2f}'
                r = np.random.default_rng(0).uniform(-2, 2, (n - 1, 200))
                r = r[:, np.abs(sym.singular_value(r)) > 1e-3]
                a_s, f_s = sym.A(r), sym.height(r)
                dA = f'{np.max(np.abs(a_s - num.A(r)) / np.maximum(1, np.abs(a_s))):.1e}'
                dF = f'{np.max(np.abs(f_s - num.height(r)) / np.maximum(1, np.abs(f_s))):.1e}'
            print(f'{kind:9s} {n:2d} {t_num:10.2f} {sym_s:>11s} {dA:>10s} {dF:>10s}',
                  flush=True)


if __name__ == '__main__':
    main()
