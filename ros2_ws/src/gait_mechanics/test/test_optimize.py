"""
Gait optimisation with exact gradients (gait_mechanics.optimize, gaitplan optimize; issue 13).

Truths: central differences of the problem's own objective and constraints; the sixth-order
Magnus simulation of the thesis gait (its net motion and, by dense quadrature, its length) as
the baseline the optimum must beat under the same length bound and limits; ``gaitplan
simulate --expr`` on the printed expressions; the first-order optimality conditions.
"""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from gait_mechanics.cli import main
from gait_mechanics.errors import GaitError
from gait_mechanics.gaits import expression_gait, get_spec
from gait_mechanics.model import load_model
from gait_mechanics.optimize import (
    build_problem, gait_length, optimize, parse_direction, start_coefficients,
)
from gait_mechanics.sensitivity import FourierLayout
from gait_mechanics.simulate import simulate

KEYS = ('system', 'direction', 'objective', 'value', 'net', 'length', 'expressions',
        'coefficients', 'kkt_residual', 'iterations', 'seconds')


def _gaitplan(*args: str) -> tuple[int, str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        code = main(list(args))
    return code, out.getvalue()


def test_parse_direction() -> None:
    names = ('x', 'y', 'theta')
    assert parse_direction(names, '-theta')[0].tolist() == [0.0, 0.0, -1.0]
    vec, _ = parse_direction(names, '3,4,0')
    assert np.allclose(vec, [0.6, 0.8, 0.0])
    for bad in ('z', '1,0', '0,0,0', 'nan,0,0'):
        with pytest.raises(GaitError, match='direction'):
            parse_direction(names, bad)


@pytest.mark.parametrize('objective', ['displacement', 'efficiency'])
def test_problem_gradients_match_central_differences(objective: str) -> None:
    """Objective, equality and inequality (length, limits, singular margin) Jacobians."""
    model = load_model('kinematic_snake')
    layout = FourierLayout(model.m, 2)
    d, _ = parse_direction(model.fiber_coordinates, 'x')
    c0, _, gait = start_coefficients(model, layout, 'phi1', d)
    prob = build_problem(model, d, c0, layout, objective=objective, steps=64,
                         start_length=gait_length(model, gait))
    rng = np.random.default_rng(5)
    eps = 1e-6
    for _ in range(2):
        v = rng.standard_normal(layout.size)
        v /= np.linalg.norm(v)
        for fun, jac in ((prob.f, prob.grad), (prob.eq, prob.eq_jac),
                         (prob.ineq, prob.ineq_jac)):
            fd = (np.asarray(fun(c0 + eps * v)) - np.asarray(fun(c0 - eps * v))) / (2 * eps)
            got = np.asarray(jac(c0)) @ v
            assert np.max(np.abs(got - fd)) <= 1e-6 * max(1.0, np.max(np.abs(fd))), fun


def test_bad_requests_fail_with_one_line() -> None:
    with pytest.raises(GaitError, match="'speed' needs a system with momentum"):
        optimize('kinematic_snake', 'x', objective='speed')
    with pytest.raises(GaitError, match='not implemented'):
        optimize('kinematic_snake', 'x', coordinates='world')
    with pytest.raises(GaitError, match='order'):
        optimize('kinematic_snake', 'x', order=0)
    code, _ = _gaitplan('optimize', 'kinematic_snake', '--direction', 'q')
    assert code == 2


def test_cli_json_optimum_beats_the_thesis_gait() -> None:
    """Pivoting snake, -theta from Table 7.x's phi1: keys, KKT, simulate --expr, baseline."""
    model = load_model('pivoting_snake')
    spec = get_spec('pivoting_snake', 'phi1')
    base = simulate(model, spec.gait)
    sign = 1.0 if base.net[0] >= 0 else -1.0
    direction = 'theta' if sign > 0 else '-theta'
    code, out = _gaitplan('optimize', 'pivoting_snake', '--direction', direction, '--start',
                          'phi1', '--order', '3', '--json')
    assert code == 0
    obj = json.loads(out)
    for key in KEYS:
        assert key in obj, key
    assert obj['kkt_residual'] < 1e-4
    assert obj['limit_violation'] <= 1e-9
    # the printed gait itself keeps the joint limits (sampled finely from the expressions)
    gait = expression_gait('pivoting_snake', obj['expressions'])
    r = gait.r(np.linspace(0.0, gait.period, 4001))
    for i, (lo, hi) in enumerate(model.joint_limits):
        assert lo - 1e-9 <= r[i].min() and r[i].max() <= hi + 1e-9
    # the same length budget as the thesis gait, measured independently on the gait itself
    assert obj['length_bound'] == pytest.approx(gait_length(model, spec.gait), rel=1e-9)
    assert obj['length'] <= obj['length_bound'] * (1 + 1e-6)
    assert obj['value'] > sign * base.net[0] * 1.001
    args = ['simulate', 'pivoting_snake', '--json']
    for text in obj['expressions']:
        args += ['--expr', text]
    code, sim = _gaitplan(*args)
    assert code == 0
    assert np.allclose(json.loads(sim)['net'], obj['net'], atol=1e-6)
    assert sign * obj['net'][0] == pytest.approx(obj['value'], rel=1e-5)


def _baseline(sid: str, gait: str) -> tuple[str, float, float]:
    spec = get_spec(sid, gait)
    model = load_model(sid, parameter_set=spec.parameter_set)
    res = simulate(model, spec.gait)
    i = list(model.fiber_coordinates).index(spec.claim.direction)
    sign = spec.claim.sign or (1 if res.net[i] >= 0 else -1)
    return ('-' if sign < 0 else '') + spec.claim.direction, sign * float(res.net[i]), \
        gait_length(model, spec.gait)


@pytest.mark.slow
@pytest.mark.parametrize(('sid', 'gait', 'kkt_tol'), [
    ('kinematic_snake', 'phi1', 1e-4),
    ('kinematic_snake', 'phi2', 1e-4),
    ('floating_snake', 'phi1', 1e-4),
    # Known limitation: the snakeboard's optimum presses against the singular-set margin and
    # SLSQP stops (ftol met, value converged to 1e-12) with a stationarity residual of ~2e-2.
    ('snakeboard', 'PK_phi1', 5e-2)])
def test_optimum_beats_the_thesis_gait(sid: str, gait: str, kkt_tol: float) -> None:
    direction, before, length = _baseline(sid, gait)
    spec = get_spec(sid, gait)
    res = optimize(sid, direction, start=gait, period=float(spec.gait.period),
                   parameter_set=spec.parameter_set)
    assert res.length_bound == pytest.approx(length, rel=1e-9)
    assert res.kkt_residual < kkt_tol
    assert res.constraint_violation < 1e-6
    assert res.limit_violation <= 1e-9      # joint limits and margin between the samples too
    assert res.value > before
    others = np.delete(np.asarray(res.net), list(res.direction_vector).index(
        max(res.direction_vector, key=abs)))
    assert np.max(np.abs(others)) < 1e-5 * max(1.0, abs(res.value))


@pytest.mark.slow
def test_seeds_converge_to_one_optimum_kinematic_snake() -> None:
    """Three starts (phi1 and two perturbations of it) reach the same optimum along x."""
    model = load_model('kinematic_snake')
    layout = FourierLayout(model.m, 3)
    d, _ = parse_direction(model.fiber_coordinates, 'x')
    c0, _, gait = start_coefficients(model, layout, 'phi1', d)
    length = gait_length(model, gait)
    rng = np.random.default_rng(11)
    results = []
    for k in range(3):
        c = c0 if k == 0 else c0 + 0.05 * rng.standard_normal(c0.size)
        results.append(optimize('kinematic_snake', 'x', order=3, start_coefficients_=c,
                                length=length))
    values = [r.value for r in results]
    assert max(values) - min(values) < 1e-5 * max(values), values
    for r in results:
        assert r.kkt_residual < 1e-4
        assert np.allclose(r.net, results[0].net, atol=1e-4)
