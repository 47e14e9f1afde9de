"""Tests of the simulations: reduced (Lie-group) against full (Lagrange-d'Alembert), laws."""

from __future__ import annotations

from collections.abc import Callable
import math
from typing import Any

import numpy as np
import pytest

from gait_mechanics.catalog import get_description, SYSTEM_IDS
from gait_mechanics.errors import GaitError
from gait_mechanics.evaluation import dynamic_phase, geometric_phase_line, momentum_along
from gait_mechanics.full_dynamics import build_full_dynamics
from gait_mechanics.gaits import ExpressionGait, get_gait, library_gaits
from gait_mechanics.lie import SE2, SO3
from gait_mechanics.simulate import (
    _C3, magnus6_steps, MAX_CYCLES, predict_motion, simulate,
)

TOL = 1e-8
LIBRARY = [(sid, spec.name) for sid in SYSTEM_IDS for spec in library_gaits(sid)]


def _spec(sid: str, name: str) -> Any:
    return next(s for s in library_gaits(sid) if s.name == name)


@pytest.mark.parametrize(('sid', 'name'), [(s, n) for s, n in LIBRARY
                                           if get_description(s).bodies])
def test_reduced_and_full_agree_over_three_cycles(model_of: Callable[..., Any], sid: str,
                                                  name: str) -> None:
    spec = _spec(sid, name)
    model = model_of(sid, None, spec.parameter_set)
    red = simulate(model, spec.gait, cycles=3)
    full = simulate(model, spec.gait, cycles=3, method='full')
    scale = 1.0 + np.max(np.abs(red.per_cycle))
    assert np.max(np.abs(red.per_cycle - full.per_cycle)) < TOL * scale
    # zeta: the reduced quadrature of xi against the full route's integral of
    # T_g L_{g^-1} g_dot, and against I_GEO + I_DYN computed separately.
    assert np.max(np.abs(red.zeta - full.zeta)) < TOL * scale
    assert np.max(np.abs(red.zeta - (red.I_geo + red.I_dyn))) < TOL * scale
    # I_GEO, I_DYN against the independent quadratures of gait_mechanics.evaluation
    assert np.max(np.abs(red.I_geo - geometric_phase_line(model, spec.gait, cycles=3))) \
        < TOL * scale
    assert np.max(np.abs(red.I_dyn - dynamic_phase(model, spec.gait, cycles=3))) < TOL * scale
    np.testing.assert_allclose(red.net_matrix, model.group.matrix(red.net), atol=1e-14)


@pytest.mark.parametrize('group', [SE2, SO3])
def test_magnus6_is_sixth_order(group: Any) -> None:
    """Halving the step divides the error by about 64 (reference: solve_ivp on matrices)."""
    from scipy.integrate import solve_ivp

    def xi(t: np.ndarray) -> np.ndarray:
        return np.stack([np.sin(t) + 0.3, np.cos(2 * t), 0.5 * np.sin(3 * t) + 0.2], -1)

    def f(t: float, y: np.ndarray) -> np.ndarray:
        return (y.reshape(3, 3) @ group.hat(xi(np.array(t)))).ravel()

    ref = solve_ivp(f, (0, 2.0), np.eye(3).ravel(), method='DOP853', rtol=1e-13,
                    atol=1e-13).y[:, -1].reshape(3, 3)
    errs = []
    for n in (10, 20):
        e = np.linspace(0, 2.0, n + 1)
        h = np.diff(e)
        nodes = e[:-1, None] + h[:, None] * _C3
        steps = group.exp_matrix(magnus6_steps(group, xi(nodes), h))
        g = np.eye(3)
        for s in steps:
            g = g @ s
        errs.append(np.max(np.abs(g - ref)))
    assert 40 < errs[0] / errs[1] < 90


@pytest.mark.parametrize('sid', ['floating_snake', 'four_link_snake'])
def test_floating_snake_com_and_angular_momentum_stay_zero(model_of: Callable[..., Any],
                                                           sid: str) -> None:
    """Full route: the COM stays put and the total angular momentum stays zero."""
    spec = library_gaits(sid)[0]
    model = model_of(sid)
    res = simulate(model, spec.gait, cycles=1, method='full')
    desc = get_description(sid)
    dyn = build_full_dynamics(desc, desc.resolve_parameters())
    sel = slice(1, None, 9)
    t = res.t[sel]
    q = np.vstack([res.g[sel].T, spec.gait.r(t)])
    qd = np.vstack([res.g_dot[sel].T, spec.gait.r_dot(t)])
    pos = dyn.positions(q)
    com = np.einsum('b,bdn->dn', dyn.masses, pos) / np.sum(dyn.masses)
    np.testing.assert_allclose(com, 0.0, atol=1e-9)
    # Velocities of every body by central differences along q_dot (O(h^2) accurate).
    h = 1e-5
    vel = (dyn.positions(q + h * qd) - dyn.positions(q - h * qd)) / (2 * h)
    omega = (dyn.angles(q + h * qd) - dyn.angles(q - h * qd)) / (2 * h)
    ang = (np.einsum('b,bn->n', dyn.masses, pos[:, 0] * vel[:, 1] - pos[:, 1] * vel[:, 0])
           + np.einsum('b,bn->n', dyn.inertias, omega))
    lin = np.einsum('b,bdn->dn', dyn.masses, vel)
    np.testing.assert_allclose(ang, 0.0, atol=1e-8)
    np.testing.assert_allclose(lin, 0.0, atol=1e-8)
    assert np.max(np.abs(omega)) > 0.1  # the bodies do move


def test_reversed_gait_inverts_net_motion(model_of: Callable[..., Any]) -> None:
    for sid, name in (('floating_snake', 'phi1'), ('kinematic_snake', 'phi3'),
                      ('rr_pivot', 'phi1')):
        model = model_of(sid)
        gait = get_gait(sid, name)
        fwd = simulate(model, gait)
        back = simulate(model, gait.reversed())
        np.testing.assert_allclose(back.net_matrix @ fwd.net_matrix, np.eye(3), atol=1e-10)


def test_time_scaling_leaves_kinematic_net_motion_unchanged(
        model_of: Callable[..., Any]) -> None:
    for sid, name in (('kinematic_snake', 'phi1'), ('snakeboard', 'PK_phi3')):
        model = model_of(sid)
        gait = get_gait(sid, name)
        a = simulate(model, gait, cycles=2)
        b = simulate(model, gait, cycles=2, period=0.7)
        np.testing.assert_allclose(a.net, b.net, atol=1e-10)


def test_singular_gait_is_rejected_with_time_and_shape(model_of: Callable[..., Any]) -> None:
    model = model_of('kinematic_snake')
    gait = ExpressionGait(name='bad', expressions=('0.5 + sin(t)', '-0.5 - sin(t) + 0.1*t*0'))
    with pytest.raises(GaitError, match=r"'bad' reaches the singular set .* at t = .* s, r ="):
        simulate(model, gait)
    crossing = ExpressionGait(name='cross', expressions=('0.3 + cos(t)', '0.3 + sin(t)'))
    with pytest.raises(GaitError, match=r'singular set of kinematic_snake at t = \d'):
        simulate(model, crossing)


def test_bad_arguments(model_of: Callable[..., Any]) -> None:
    model = model_of('floating_snake')
    gait = get_gait('floating_snake', 'phi1')
    for cycles in (0, -1, MAX_CYCLES + 1, 1.5, True):
        with pytest.raises(GaitError, match='cycles'):
            simulate(model, gait, cycles=cycles)  # type: ignore[arg-type]
    with pytest.raises(GaitError, match='period'):
        simulate(model, gait, period=0.0)
    with pytest.raises(GaitError, match='method'):
        simulate(model, gait, method='euler')
    with pytest.raises(GaitError, match='does not close'):
        simulate(model, ExpressionGait(expressions=('t', '0')))
    with pytest.raises(GaitError, match='base variables'):
        simulate(model, ExpressionGait(expressions=('sin(t)',)))


def test_predict_motion_matches_simulate_and_constant_momentum(
        model_of: Callable[..., Any]) -> None:
    model = model_of('snakeboard')
    gait = get_gait('snakeboard', 'KD_phi1')
    t = np.linspace(0.0, 2 * math.pi, 801)
    pred = predict_motion(model, t, gait.r(t), r_dot=gait.r_dot(t))
    ref = simulate(model, gait)
    np.testing.assert_allclose(pred.g[-1], ref.net, atol=1e-6)
    # Fixed shape with initial momentum: xi = Gamma_bar(r) rho0 is constant, g = exp(xi t).
    r0 = np.array([0.3, 0.1])
    ts = np.linspace(0.0, 2.0, 11)
    rho0 = 0.7
    pred = predict_motion(model, ts, np.repeat(r0[:, None], ts.size, axis=1), rho0=rho0)
    xi = np.asarray(model.Gamma_bar(r0[:, None]))[:, 0, 0] * rho0
    np.testing.assert_allclose(pred.g[-1], SE2.exp(xi * 2.0), atol=1e-12)
    np.testing.assert_allclose(pred.rho[0], rho0, atol=1e-14)


def test_rho_follows_the_full_dynamics_momentum_with_a_massive_middle_link(
        model_of: Callable[..., Any]) -> None:
    """Check rho = f p, p = Omega (I xi + IA r_dot) on the full route (erratum 22 robot)."""
    model = model_of('vi_snakeboard', {'m_c': 0.5, 'j_c': 0.05})
    gait = ExpressionGait(expressions=('3*pi/4*sin(t)', 'sin(t) + 0.2'))
    coef = model.momentum_residual(gait.r(np.linspace(0.1, 6.0, 9)))
    assert np.max(np.abs(coef)) > 1e-3  # no exact integrating factor for these parameters
    red = simulate(model, gait)
    full = simulate(model, gait, method='full')
    np.testing.assert_allclose(red.net, full.net, atol=1e-8)
    for k in range(5, full.t.size - 1, 23):
        r = full.r[:, k:k + 1]
        xi = SE2.lifted_action(full.g[k]) @ full.g_dot[k]
        M = np.asarray(model.mass_matrix(r)).reshape(5, 5)
        omega = np.asarray(model.Omega(r)).reshape(-1)
        p = omega @ (M[:3, :3] @ xi + M[:3, 3:] @ gait.r_dot(full.t[k]))
        f = float(np.asarray(model.integrating_factor(r)).ravel()[0])
        rho = momentum_along(model, gait, np.array([full.t[k]]))[0, 0]
        assert abs(f * p - rho) < 1e-8 * (1 + abs(f * p))
