"""Lie groups: exp/log, lifted actions and the Magnus integrator against independent routes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from gait_mechanics.errors import ModelError
from gait_mechanics.lie import SE2, SO2, SO3, group_by_name

GROUPS = [SE2, SO2, SO3]


def _rand_xi(rng: np.random.Generator, dim: int, scale: float = 1.5) -> np.ndarray:
    return rng.uniform(-scale, scale, dim)


@pytest.mark.parametrize('grp', GROUPS, ids=lambda g: g.name)
def test_exp_matches_matrix_exponential(grp) -> None:
    rng = np.random.default_rng(1)
    for _ in range(20):
        xi = _rand_xi(rng, grp.dim)
        assert np.allclose(grp.exp_matrix(xi), expm(grp.hat(xi)), atol=1e-12)


@pytest.mark.parametrize('grp', GROUPS, ids=lambda g: g.name)
def test_exp_log_round_trip(grp) -> None:
    rng = np.random.default_rng(2)
    cases = [_rand_xi(rng, grp.dim) for _ in range(30)]
    cases += [np.full(grp.dim, 1e-10), np.zeros(grp.dim)]
    if grp is SO3:
        cases.append(np.array([0.0, 0.0, np.pi - 1e-6]))
        cases.append(np.array([np.pi - 1e-3, 0.0, 0.0]) / np.sqrt(1.0))
    for xi in cases:
        back = grp.log(grp.exp(xi))
        assert np.allclose(grp.exp_matrix(back), grp.exp_matrix(xi), atol=1e-9)
        if np.linalg.norm(xi) < np.pi - 1e-2:
            assert np.allclose(back, xi, atol=1e-9)


@pytest.mark.parametrize('grp', GROUPS, ids=lambda g: g.name)
def test_matrix_coords_compose_inverse(grp) -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-1.2, 1.2, grp.dim)
        h = rng.uniform(-1.2, 1.2, grp.dim)
        assert np.allclose(grp.coords(grp.matrix(q)), q)
        assert np.allclose(grp.matrix(grp.compose(q, h)), grp.matrix(q) @ grp.matrix(h))
        assert np.allclose(grp.compose(q, grp.inverse(q)), grp.identity(), atol=1e-12)


@pytest.mark.parametrize('grp', GROUPS, ids=lambda g: g.name)
def test_lifted_action_is_body_velocity(grp) -> None:
    """T_g L_{g^-1} q_dot equals vee(G^-1 dG/dt) by central differences of the matrix."""
    rng = np.random.default_rng(4)
    for _ in range(10):
        q = rng.uniform(-1.2, 1.2, grp.dim)
        qd = rng.uniform(-1, 1, grp.dim)
        h = 1e-6
        dG = (grp.matrix(q + h * qd) - grp.matrix(q - h * qd)) / (2 * h)
        xi_fd = grp.vee(np.linalg.inv(grp.matrix(q)) @ dG)
        assert np.allclose(grp.lifted_action(q) @ qd, xi_fd, atol=1e-8)
        assert np.allclose(grp.lifted_action(q) @ grp.body_to_rates(q), np.eye(grp.dim))


def test_se2_lifted_action_matches_erratum_3() -> None:
    th = 0.7
    c, s = np.cos(th), np.sin(th)
    expected = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])
    assert np.allclose(SE2.lifted_action([1.0, 2.0, th]), expected)


def test_so3_lifted_action_matches_printed_euler_map() -> None:
    """The printed map [[1,0,-sin b],[0,cos a, cos b sin a],[0,-sin a, cos a cos b]] (7.1.2)."""
    a, b, g = 0.3, -0.4, 1.1
    expected = np.array([[1, 0, -np.sin(b)], [0, np.cos(a), np.cos(b) * np.sin(a)],
                         [0, -np.sin(a), np.cos(a) * np.cos(b)]])
    assert np.allclose(SO3.lifted_action([a, b, g]), expected)


@pytest.mark.parametrize('grp', GROUPS, ids=lambda g: g.name)
def test_structure_constants_match_commutators(grp) -> None:
    rng = np.random.default_rng(5)
    for _ in range(5):
        x, y = _rand_xi(rng, grp.dim), _rand_xi(rng, grp.dim)
        comm = grp.hat(x) @ grp.hat(y) - grp.hat(y) @ grp.hat(x)
        assert np.allclose(grp.hat(grp.ad(x) @ y), comm, atol=1e-12)
        c = grp.structure_constants
        assert np.allclose(np.einsum('kij,i,j->k', c, x, y), grp.ad(x) @ y)


@pytest.mark.parametrize('grp', GROUPS, ids=lambda g: g.name)
def test_integrate_constant_xi_equals_exp(grp) -> None:
    xi = np.linspace(0.4, -0.9, grp.dim)
    g0 = np.linspace(0.1, 0.3, grp.dim)
    traj = grp.integrate(g0, lambda t: xi, 0.0, 2.0, steps=7)
    expected = grp.matrix(g0) @ grp.exp_matrix(2.0 * xi)
    assert np.allclose(grp.matrix(traj.q[-1]), expected, atol=1e-12)
    assert np.allclose(grp.matrix(grp.step(g0, xi, 2.0)), expected, atol=1e-12)


def _rk4_matrix(grp, g0: np.ndarray, xi_fn, t1: float, n: int) -> np.ndarray:
    """Classical RK4 on the matrix ODE G_dot = G hat(xi(t)) (an independent route)."""
    G = grp.matrix(g0)
    h = t1 / n
    for i in range(n):
        t = i * h
        k1 = G @ grp.hat(xi_fn(t))
        k2 = (G + h / 2 * k1) @ grp.hat(xi_fn(t + h / 2))
        k3 = (G + h / 2 * k2) @ grp.hat(xi_fn(t + h / 2))
        k4 = (G + h * k3) @ grp.hat(xi_fn(t + h))
        G = G + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return G


@pytest.mark.parametrize('grp', GROUPS, ids=lambda g: g.name)
def test_integrate_varying_xi_matches_fine_rk4(grp) -> None:
    def xi_fn(t: float) -> np.ndarray:
        base = np.array([np.sin(2 * t), np.cos(t) - 0.3, 0.8 * np.sin(3 * t + 0.2)])
        return base[:grp.dim] if grp.dim == 3 else base[2:]

    g0 = np.zeros(grp.dim)
    traj = grp.integrate(g0, xi_fn, 0.0, 3.0, steps=200)
    ref = _rk4_matrix(grp, g0, xi_fn, 3.0, 3000)
    assert np.allclose(grp.matrix(traj.q[-1]), ref, atol=1e-8)
    # Fourth order: halving the step cuts the error by about 16.
    coarse = grp.matrix(grp.integrate(g0, xi_fn, 0.0, 3.0, steps=20).q[-1])
    fine = grp.matrix(grp.integrate(g0, xi_fn, 0.0, 3.0, steps=40).q[-1])
    if grp.dim > 1:
        ratio = np.abs(coarse - ref).max() / np.abs(fine - ref).max()
        assert 10 < ratio < 25


def test_integrate_t_eval_and_unwrap() -> None:
    traj = SE2.integrate([0, 0, 0], lambda t: np.array([1.0, 0.0, 1.0]), 0.0, 10.0,
                         t_eval=np.linspace(0, 10, 11), steps=100)
    assert traj.q.shape == (11, 3)
    assert np.allclose(traj.q[:, 2], np.linspace(0, 10, 11))  # theta unwrapped


def test_bad_input() -> None:
    with pytest.raises(ModelError, match='group'):
        group_by_name('SE(3)')
    with pytest.raises(ModelError, match='steps'):
        SE2.integrate([0, 0, 0], lambda t: np.zeros(3), 0, 1, steps=0)
    with pytest.raises(ModelError, match='xi'):
        SE2.step([0, 0, 0], [np.nan, 0, 0], 1.0)
    assert SO2.dim == 1 and SO3.coordinates == ('alpha', 'beta', 'gamma')
