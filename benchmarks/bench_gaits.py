"""
Benchmark of the gait simulations: one reduced and one full cycle per system, and a baseline.

Run: ``scripts/env python benchmarks/bench_gaits.py [--quick]``. For the first library gait
of every system it prints:

1. ``reduced``: :func:`gait_mechanics.simulate.simulate` (vectorised compiled evaluators,
   sixth-order Magnus on the group, rho by Gauss-Legendre quadrature, step-doubling error
   control to 1e-11), ms per cycle, warm model.
2. ``full``: the full Lagrange-d'Alembert route (DOP853 at rtol 1e-12), ms per cycle.
3. ``baseline``: scipy ``solve_ivp`` (RK45, rtol 1e-10, atol 1e-12) on the reduced
   equations lambdified from the sympy ReducedModel point by point (no compiled
   evaluators): state (g coordinates, rho), g_dot = T_e L_g xi.
4. The speed-up reduced/baseline (goal >= 10x) and the largest difference of the net motion
   between the three (accuracy check); the goal of < 20 ms per reduced cycle for the planar
   systems is marked.
"""

from __future__ import annotations

import argparse
import itertools
import math
import time
from typing import Any

import numpy as np


def _baseline(system_id: str, model: Any, gait: Any) -> tuple[np.ndarray, float]:
    import sympy as sp
    from scipy.integrate import solve_ivp

    from gait_mechanics.model import derive

    rm = derive(system_id)
    subs = {p: model.parameters[p.name] for p in rm.parameters}
    base = list(rm.base)
    A = sp.lambdify(base, (rm.A_num / rm.A_den).xreplace(subs), 'numpy')
    has_p = rm.Sigma is not None and rm.Gamma_bar is not None
    if has_p:
        G = sp.lambdify(base, rm.Gamma_bar.xreplace(subs), 'numpy')
        S = sp.lambdify(base, rm.Sigma.xreplace(subs), 'numpy')
    group = model.group
    nl = group.dim

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        r, rd = gait.r(t), gait.r_dot(t)
        xi = -np.asarray(A(*r), dtype=float) @ rd
        out = np.zeros_like(y)
        if has_p:
            xi = xi + np.asarray(G(*r), dtype=float)[:, 0] * y[nl]
            out[nl] = rd @ np.asarray(S(*r), dtype=float) @ rd
        out[:nl] = group.body_to_rates(y[:nl]) @ xi
        return out

    y0 = np.zeros(nl + (1 if has_p else 0))
    t0 = time.perf_counter()
    y = y0
    breaks = gait.breakpoints(1)
    for lo, hi in itertools.pairwise(breaks):
        sol = solve_ivp(rhs, (lo, hi), y, method='RK45', rtol=1e-10, atol=1e-12)
        y = sol.y[:, -1]
    return y[:nl], time.perf_counter() - t0


def _time(fn: Any, repeat: int) -> tuple[Any, float]:
    best = math.inf
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return out, best


def main() -> None:
    """Print the benchmark table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--quick', action='store_true', help='one repetition, fewer systems')
    args = parser.parse_args()
    from gait_mechanics.catalog import SYSTEM_IDS
    from gait_mechanics.gaits import library_gaits
    from gait_mechanics.model import load_model
    from gait_mechanics.simulate import simulate

    repeat = 1 if args.quick else 3
    systems = SYSTEM_IDS[:3] if args.quick else SYSTEM_IDS
    print(f'{"system":16s} {"gait":10s} {"reduced ms":>10s} {"full ms":>9s} '
          f'{"baseline ms":>11s} {"speed-up":>8s} {"|red-full|":>10s} {"|red-base|":>10s}'
          f' goal')
    for sid in systems:
        spec = library_gaits(sid)[0]
        model = load_model(sid, None, spec.parameter_set)
        simulate(model, spec.gait)  # warm caches (full dynamics, lambdified gait)
        simulate(model, spec.gait, method='full')
        red, t_red = _time(lambda m=model, s=spec: simulate(m, s.gait), repeat)
        full, t_full = _time(lambda m=model, s=spec: simulate(m, s.gait, method='full'),
                             repeat)
        base, t_base = _baseline(sid, model, spec.gait)
        planar = model.group.name != 'SO(3)'
        goal = ''
        if planar:
            goal = 'ok' if t_red < 0.020 and t_base / t_red >= 10 else 'MISSED'
        else:
            goal = 'ok' if t_base / t_red >= 10 else 'MISSED'
        print(f'{sid:16s} {spec.name:10s} {1e3 * t_red:10.2f} {1e3 * t_full:9.1f} '
              f'{1e3 * t_base:11.1f} {t_base / t_red:8.1f} '
              f'{np.max(np.abs(red.net - full.net)):10.1e} '
              f'{np.max(np.abs(red.net - base)):10.1e} {goal}')


if __name__ == '__main__':
    main()
