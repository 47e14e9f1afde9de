"""
Benchmark of gait optimisation: exact gradients against scipy's finite differences.

Run: ``scripts/env python benchmarks/bench_optimize.py [--quick] [SYSTEM:GAIT:DIRECTION ...]``.

For each problem (a catalog system, the library gait it starts from, the direction), the same
SLSQP problem of :mod:`gait_mechanics.optimize` (same start, same length bound and limits,
same ``ftol``) is solved twice: with the exact gradients of objective and constraints, and
with scipy's default two-point finite differences of both. Printed per problem: wall and CPU
seconds, objective / gradient evaluations (for finite differences, the objective calls include
those spent on the differences), iterations, the optimum reached and the KKT residual, and the
ratios. The finite-difference runs integrate without the sensitivities (the plain, cheaper
integration). No timing assertions; the machine may be shared, so CPU seconds are shown too.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from gait_mechanics.gaits import get_spec
from gait_mechanics.model import load_model
from gait_mechanics.optimize import (
    build_problem, gait_length, parse_direction, start_coefficients,
)
from gait_mechanics.sensitivity import FourierLayout

DEFAULT = ('pivoting_snake:phi1:-theta', 'kinematic_snake:phi1:x', 'floating_snake:phi1:-theta',
           'snakeboard:PK_phi1:x')
QUICK = ('pivoting_snake:phi1:-theta',)


def run(system: str, gait: str, direction: str, order: int, tol: float, maxiter: int,
        exact: bool) -> dict[str, float]:
    """Solve one problem; return the figures."""
    from scipy.optimize import minimize

    spec = get_spec(system, gait)
    model = load_model(system, parameter_set=spec.parameter_set)
    layout = FourierLayout(model.m, order)
    d, _ = parse_direction(model.fiber_coordinates, direction)
    period = float(spec.gait.period)
    c0, _, g = start_coefficients(model, layout, gait, d, period=period)
    prob = build_problem(model, d, c0, layout, period=period,
                         start_length=gait_length(model, g))
    _, g0 = prob.value(prob.evaluate(c0))
    prob.scale = 0.05 / max(float(np.linalg.norm(g0)), 1e-12)
    prob.nfev = prob.njev = 0
    prob.gradient = exact          # finite differences integrate without sensitivities
    evals = [0]
    inner = prob.evaluate

    def counted(c: np.ndarray, need_grad: bool = False) -> object:  # every integration
        before = prob._last
        out = inner(c, need_grad)
        if prob._last is not before:
            evals[0] += 1
        return out

    prob.evaluate = counted  # type: ignore[method-assign]
    w0, c_0 = time.perf_counter(), time.process_time()
    res = minimize(prob.f, c0, jac=prob.grad if exact else None, method='SLSQP',
                   constraints=prob.constraints(exact),
                   options={'ftol': tol, 'maxiter': maxiter})
    wall, cpu = time.perf_counter() - w0, time.process_time() - c_0
    nf, nj = prob.nfev, prob.njev
    kkt, viol = prob.kkt(res.x, multipliers=getattr(res, 'multipliers', None))
    return {'wall': wall, 'cpu': cpu, 'nfev': nf, 'njev': nj, 'integrations': evals[0],
            'nit': res.nit, 'value': prob.value(prob.evaluate(res.x))[0], 'kkt': kkt,
            'viol': viol, 'success': float(res.success)}


def main() -> None:
    """Parse the arguments and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('problems', nargs='*', metavar='SYSTEM:GAIT:DIRECTION')
    parser.add_argument('--quick', action='store_true', help='one small problem')
    parser.add_argument('--order', type=int, default=4)
    parser.add_argument('--tol', type=float, default=1e-10)
    parser.add_argument('--maxiter', type=int, default=300)
    args = parser.parse_args()
    problems = args.problems or (QUICK if args.quick else DEFAULT)
    print(f'{"problem":38s} {"grad":5s} {"wall s":>7s} {"cpu s":>7s} {"f":>5s} {"g":>5s} '
          f'{"integr":>6s} {"it":>4s} {"value":>11s} {"kkt":>8s} {"viol":>8s}')
    for text in problems:
        system, gait, direction = text.split(':')
        rows = {}
        for exact in (True, False):
            rows[exact] = r = run(system, gait, direction, args.order, args.tol, args.maxiter,
                                  exact)
            print(f'{text:38s} {"exact" if exact else "fd":5s} {r["wall"]:7.2f} {r["cpu"]:7.2f} '
                  f'{r["nfev"]:5d} {r["njev"]:5d} {r["integrations"]:6d} {r["nit"]:4d} '
                  f'{r["value"]:11.6g} {r["kkt"]:8.1e} {r["viol"]:8.1e}', flush=True)
        e, f = rows[True], rows[False]
        print(f'{"":38s} ratio fd/exact: wall {f["wall"] / e["wall"]:.1f}x, cpu '
              f'{f["cpu"] / e["cpu"]:.1f}x, integrations '
              f'{f["integrations"] / max(e["integrations"], 1):.1f}x', flush=True)


if __name__ == '__main__':
    main()
