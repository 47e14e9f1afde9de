"""
Exact gradients of the net motion per cycle (gait_mechanics.sensitivity, issue 13).

Truths: central finite differences of the same discrete objective (the gradient must be its
derivative, relative error < 1e-6), the sixth-order Magnus simulation of
:mod:`gait_mechanics.simulate` (an independent integrator) for the net motion itself, and
central differences of the compiled A, Gamma_bar, Sigma, c and mass matrix for the generated
shape derivatives.
"""

from __future__ import annotations

import numpy as np
import pytest

from gait_mechanics.catalog import available_system_ids
from gait_mechanics.errors import GaitError
from gait_mechanics.gaits import FourierGait, library_gaits
from gait_mechanics.model import load_model
from gait_mechanics.sensitivity import FourierLayout, net_motion
from gait_mechanics.simulate import simulate

SYSTEMS = available_system_ids()
#: The systems compiled by the symbolic route, which carries the shape derivatives (the
#: numeric route of the viscous swimmer has none yet: its gradient is refused, see below).
DIFFERENTIABLE = tuple(s for s in SYSTEMS if load_model(s).has_shape_derivatives)
#: (system, parameter set): every system at its defaults, and the Chapter 8 robot, whose f is
#: not an integrating factor (rho_dot has the (c . r_dot) rho term).
CASES = [(sid, None) for sid in DIFFERENTIABLE] + [('vi_snakeboard', 'ch8_robot')]


def _start(sid: str, order: int, seed: int = 3, parameter_set: str | None = None
           ) -> tuple[object, FourierLayout, np.ndarray, float]:
    """Return a perturbed Fourier projection of the first library gait (regular shapes)."""
    model = load_model(sid, parameter_set=parameter_set)
    layout = FourierLayout(model.m, order)
    gait = library_gaits(sid)[0].gait
    s = np.linspace(0.0, 2 * np.pi, 128, endpoint=False)
    c = layout.project(gait.r(s * gait.period / (2 * np.pi)))
    c = c + 0.02 * np.random.default_rng(seed).standard_normal(c.size)
    return model, layout, c, float(gait.period)


def _fourier_gait(layout: FourierLayout, c: np.ndarray, period: float) -> FourierGait:
    a0, a, b = layout.split(c)
    return FourierGait(a0=tuple(a0), a=tuple(map(tuple, a)), b=tuple(map(tuple, b)),
                       period=period)


@pytest.mark.parametrize(('sid', 'parameter_set'), CASES)
def test_gradient_matches_central_differences(sid: str, parameter_set: str | None) -> None:
    """Directional derivatives along random directions (all coefficients at once)."""
    model, layout, c, period = _start(sid, order=2, parameter_set=parameter_set)
    if parameter_set == 'ch8_robot':
        assert model.integrating_factor_exact is False
    rng = np.random.default_rng(7)
    eps = 1e-5
    for metric in ('kinetic', 'euclidean'):
        nm = net_motion(model, layout, c, period=period, steps=64, metric=metric)
        for _ in range(3):
            v = rng.standard_normal(layout.size)
            v /= np.linalg.norm(v)
            hi = net_motion(model, layout, c + eps * v, period=period, steps=64, metric=metric)
            lo = net_motion(model, layout, c - eps * v, period=period, steps=64, metric=metric)
            fd_net = (hi.net - lo.net) / (2 * eps)
            fd_len = (hi.length - lo.length) / (2 * eps)
            err_net = np.max(np.abs(fd_net - nm.net_jac @ v)) / np.max(np.abs(fd_net))
            err_len = abs(fd_len - nm.length_grad @ v) / abs(fd_len)
            assert err_net < 1e-6, (sid, metric, err_net)
            assert err_len < 1e-6, (sid, metric, err_len)


@pytest.mark.parametrize(('sid', 'parameter_set'), CASES)
def test_net_motion_matches_the_magnus_simulation(sid: str, parameter_set: str | None) -> None:
    model, layout, c, period = _start(sid, order=3, parameter_set=parameter_set)
    nm = net_motion(model, layout, c, period=period, steps=256)
    res = simulate(model, _fourier_gait(layout, c, period))
    scale = max(1.0, float(np.max(np.abs(res.net))))
    assert np.max(np.abs(nm.net - res.net)) < 1e-6 * scale, (nm.net, res.net)
    if model.has_momentum:
        assert nm.rho_final == pytest.approx(float(np.ravel(res.rho_final)[0]), abs=1e-6)
    assert np.allclose(nm.matrix, res.net_matrix, atol=1e-6 * scale)


def test_a_numeric_route_model_refuses_gradients_but_integrates() -> None:
    assert 'purcell_swimmer' in SYSTEMS and 'purcell_swimmer' not in DIFFERENTIABLE
    model, layout, c, period = _start('purcell_swimmer', order=2)
    with pytest.raises(GaitError, match='purcell_swimmer: exact gradients need the shape '
                       'derivatives of the symbolic route'):
        net_motion(model, layout, c, period=period)
    nm = net_motion(model, layout, c, period=period, steps=256, gradient=False)
    res = simulate(model, _fourier_gait(layout, c, period))
    assert np.max(np.abs(nm.net - res.net)) < 1e-6 * max(1.0, float(np.max(np.abs(res.net))))


@pytest.mark.parametrize('sid', DIFFERENTIABLE)
def test_generated_shape_derivatives(sid: str) -> None:
    model = load_model(sid)
    gait = library_gaits(sid)[0].gait
    r = gait.r(np.linspace(0.0, gait.period, 7))
    eps = 1e-6
    pairs = [(model.A, model.A_jacobian), (model.mass_matrix, model.mass_matrix_jacobian),
             (model.singular_value, model.singular_value_jacobian)]
    if model.has_momentum:
        pairs += [(model.Gamma_bar, model.Gamma_bar_jacobian),
                  (model.Sigma, model.Sigma_jacobian),
                  (model.momentum_residual, model.momentum_residual_jacobian)]
    for fn, jac in pairs:
        J = np.asarray(jac(r))
        for p in range(model.m):
            e = np.zeros((model.m, 1))
            e[p] = eps
            fd = (np.asarray(fn(r + e)) - np.asarray(fn(r - e))) / (2 * eps)
            got = J[..., p, :] if fn is not model.singular_value else J[p]
            assert np.allclose(got, fd, rtol=1e-5, atol=1e-6 * max(1.0, np.abs(fd).max())), \
                (sid, fn.__name__, p)


def test_projection_recovers_fourier_coefficients() -> None:
    layout = FourierLayout(2, 3)
    c = np.random.default_rng(0).standard_normal(layout.size)
    s = np.linspace(0.0, 2 * np.pi, 32, endpoint=False)
    r, _ = layout.curve(c, s)
    assert np.allclose(layout.project(r), c, atol=1e-12)
    gait = _fourier_gait(layout, c, 2 * np.pi)
    assert np.allclose(gait.r(s), r, atol=1e-12)


@pytest.mark.parametrize(('sid', 'parameter_set'), [
    ('kinematic_snake', None), ('vi_snakeboard', 'ch8_robot')])
def test_plain_integration_is_the_same_objective(sid: str, parameter_set: str | None) -> None:
    """gradient=False (the finite-difference baseline) computes the same net and length."""
    model, layout, c, period = _start(sid, order=3, parameter_set=parameter_set)
    full = net_motion(model, layout, c, period=period, steps=64)
    plain = net_motion(model, layout, c, period=period, steps=64, gradient=False)
    assert np.array_equal(full.net, plain.net)
    assert full.length == plain.length
    assert plain.net_jac.shape == (model.l, 0) and plain.length_grad.shape == (0,)
