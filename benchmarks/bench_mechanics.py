"""
Benchmark of the mechanics core: derivation, cache, CLI and grid evaluation.

Run: ``scripts/env python benchmarks/bench_mechanics.py [--grid N] [--repeat K]``.  Prints:

1. Cold derivation per catalog system into an empty cache directory (reduction, code
   generation with CSE, writing and importing the module), split into the symbolic reduction
   and the rest, and the total against the target (< 60 s for every system).
2. Cached load: ``load_model`` in a fresh process on a warm cache (the numpy import; the
   import of gait_mechanics.model plus the call; the whole process including the interpreter
   start), against the target (< 0.3 s), and whether sympy was imported.
3. ``gaitplan inspect SYSTEM --at ... --json`` process wall time on a warm cache.
4. The floating snake's A and height functions on an N x N grid (default 256): the compiled
   evaluators against a hand-written numpy closed form of the printed A (7.1.1) and F3
   (erratum 2) in the same run, with the ratio (goal <= 2) and the maximum difference.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_cold(cache_dir: Path) -> list[tuple[str, float, float]]:
    from gait_mechanics.catalog import available_system_ids, get_description
    from gait_mechanics.model import clear_memory_cache, load_model
    from gait_mechanics.reduction import reduce

    rows = []
    for sid in available_system_ids():
        desc = get_description(sid)
        t0 = time.perf_counter()
        reduce(desc)
        t_reduce = time.perf_counter() - t0
        clear_memory_cache()
        t0 = time.perf_counter()
        load_model(sid, cache_dir=cache_dir)
        t_total = time.perf_counter() - t0
        rows.append((sid, t_reduce, t_total))
    return rows


_WARM = '''
import sys, time
t0 = time.perf_counter()
import numpy
t1 = time.perf_counter()
from gait_mechanics.model import load_model
m = load_model(sys.argv[1], cache_dir=sys.argv[2])
t2 = time.perf_counter()
print(t1 - t0, t2 - t1, 'sympy' in sys.modules)
'''


def bench_warm(cache_dir: Path,
               systems: list[str]) -> list[tuple[str, float, float, float, bool]]:
    rows = []
    for sid in systems:
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, '-c', _WARM, sid, str(cache_dir)],
                             capture_output=True, text=True, check=True)
        wall = time.perf_counter() - t0
        t_np, call, sym = out.stdout.split()
        rows.append((sid, float(t_np), float(call), wall, sym == 'True'))
    return rows


def bench_inspect(cache_dir: Path, systems: list[str]) -> list[tuple[str, float]]:
    exe = shutil.which('gaitplan')
    cmd = [exe] if exe else [sys.executable, '-m', 'gait_mechanics.cli']
    env = dict(os.environ, GAIT_PLANNER_CACHE=str(cache_dir))
    at = {'trikke': '0.4', 'four_link_snake': '0.3,-0.4,0.5'}
    rows = []
    for sid in systems:
        args = [*cmd, 'inspect', sid, '--at', at.get(sid, '0.3,-0.4'), '--json']
        t0 = time.perf_counter()
        subprocess.run(args, capture_output=True, text=True, check=True, env=env)
        rows.append((sid, time.perf_counter() - t0))
    return rows


def closed_form_A(a1: np.ndarray, a2: np.ndarray) -> np.ndarray:
    """Return the printed A of the floating snake (7.1.1), shape (3, 2, ...)."""
    c1, c2, c12 = np.cos(a1), np.cos(a2), np.cos(a1 - a2)
    D = 19 + 6 * c1 + 2 * c12 + 6 * c2
    zero = np.zeros_like(a1)
    return np.array([[zero, zero], [zero, zero],
                     [(5 + 3 * c1 + c12) / D, (5 + c12 + 3 * c2) / D]])


def closed_form_height(a1: np.ndarray, a2: np.ndarray) -> np.ndarray:
    """Return the printed height functions (F1 = F2 = 0, F3 of erratum 2), shape (3, ...)."""
    D = 19 + 6 * np.cos(a1) + 2 * np.cos(a1 - a2) + 6 * np.cos(a2)
    zero = np.zeros_like(a1)
    return np.array([zero, zero, 24 * (np.sin(a1) - np.sin(a2)) / D ** 2])


def bench_grid(cache_dir: Path, n: int, repeat: int) -> list[tuple[str, float, float, float]]:
    from gait_mechanics.model import load_model

    model = load_model('floating_snake', cache_dir=cache_dir)
    ax = np.linspace(-np.pi, np.pi, n)
    grid = np.stack(np.meshgrid(ax, ax, indexing='ij'))
    rows = []
    for name, compiled, closed in (
            ('A', lambda: model.A(grid), lambda: closed_form_A(grid[0], grid[1])),
            ('height', lambda: model.height(grid), lambda: closed_form_height(grid[0],
                                                                             grid[1]))):
        t_c = _best(compiled, repeat)
        t_h = _best(closed, repeat)
        diff = float(np.max(np.abs(compiled() - closed())))
        rows.append((name, t_c, t_h, diff))
    return rows


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--grid', type=int, default=256)
    parser.add_argument('--repeat', type=int, default=7)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix='bench_mechanics_') as tmp:
        cache_dir = Path(tmp)
        print('1. Cold derivation per system (empty cache)')
        print(f'   {"system":16s} {"reduce [s]":>10s} {"total [s]":>10s}')
        cold = bench_cold(cache_dir)
        for sid, t_r, t_t in cold:
            print(f'   {sid:16s} {t_r:10.2f} {t_t:10.2f}')
        total = sum(r[2] for r in cold)
        print(f'   {"all":16s} {"":10s} {total:10.2f}   target < 60 s: '
              f'{"met" if total < 60 else "NOT met"}')
        systems = [r[0] for r in cold]

        print('\n2. Cached load in a fresh process (warm cache)')
        print(f'   {"system":16s} {"numpy import":>12s} {"load [s]":>9s} {"process [s]":>11s} '
              f'{"sympy":>6s}')
        warm = bench_warm(cache_dir, systems)
        for sid, t_np, call, wall, sym in warm:
            print(f'   {sid:16s} {t_np:12.3f} {call:9.3f} {wall:11.3f} '
                  f'{"yes" if sym else "no":>6s}')
        worst = max(r[2] for r in warm)
        worst_np = max(r[1] + r[2] for r in warm)
        print(f'   worst load (import gait_mechanics.model + load_model) {worst:.3f} s, with the '
              f'numpy import {worst_np:.3f} s   target < 0.3 s: '
              f'{"met" if worst < 0.3 else "NOT met"}')

        print('\n3. gaitplan inspect --json, process wall time (warm cache)')
        for sid, wall in bench_inspect(cache_dir, systems):
            print(f'   {sid:16s} {wall:9.3f} s')

        print(f'\n4. Floating snake on a {args.grid} x {args.grid} grid (best of {args.repeat})')
        print(f'   {"quantity":8s} {"compiled [ms]":>13s} {"closed form [ms]":>16s} '
              f'{"ratio":>6s} {"max |diff|":>11s}')
        for name, t_c, t_h, diff in bench_grid(cache_dir, args.grid, args.repeat):
            print(f'   {name:8s} {1e3 * t_c:13.2f} {1e3 * t_h:16.2f} {t_c / t_h:6.2f} '
                  f'{diff:11.2e}')
        print('   goal: ratio <= 2')
    return 0


if __name__ == '__main__':
    sys.exit(main())
