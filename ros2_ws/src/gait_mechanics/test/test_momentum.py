"""
Check the momentum equations (eqs. 5.4, 5.7-5.9) against the full Lagrange equations.

The independent route: the Lagrangian in the full coordinates q = (x, y, theta, r) is built
from the description's bodies in the inertial frame, the wheels give Pfaffian rows
W(q) q_dot = 0, and with the shape r(t) prescribed the equations
``M q_ddot + h = W^T lambda + (0, tau)`` are solved for (g_ddot, lambda) and integrated with a
tight-tolerance Runge-Kutta method (no Lie algebra, no reduction).  Along that solution the
momentum ``p = Omega (T_e L_g)^T dL/dg_dot`` is compared with the solution of the reduced
ODE ``p_dot = r_dot^T sigma_rr r_dot + (sigma_rp . r_dot) p``, and ``f p`` with the solution of
``rho_dot = r_dot^T Sigma r_dot``; the body velocity with ``-A r_dot + Gamma_bar rho``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
import sympy as sp

from gait_mechanics.catalog import available_system_ids, get_description

_T = sp.Symbol('t', real=True)
PATHS = {
    # Prescribed shapes away from the singular sets and Omega's normalisation singularities.
    'snakeboard': (0.6 + 0.3 * sp.sin(1.3 * _T), 0.8 * sp.sin(_T)),
    'vi_snakeboard': (0.6 + 0.3 * sp.sin(1.3 * _T), -0.5 + 0.4 * sp.cos(_T)),
    'trikke': (1.0 + 0.5 * sp.sin(1.3 * _T),),
}


def _full_equations(desc):
    """Return numeric (M, h, W, Wdot_qdot) of the full Lagrangian (SE(2) fibers)."""
    x, y, th = sp.symbols('x y theta', real=True)
    r = list(desc.base)
    q = [x, y, th, *r]
    qd = list(sp.symbols(f'qd0:{len(q)}', real=True))
    t = sp.Symbol('t')
    funcs = [sp.Function(f'q{i}')(t) for i in range(len(q))]
    to_f = dict(zip(q, funcs, strict=True))
    c, s = sp.cos(th), sp.sin(th)
    rot = sp.Matrix([[c, -s], [s, c]])
    T = 0
    for body in desc.bodies:
        pos = sp.Matrix([x, y]) + rot * sp.Matrix(body.position)
        ang = th + body.orientation
        vel = sp.diff(pos.subs(to_f), t)
        om = sp.diff(ang.subs(to_f), t)
        T += body.mass * (vel.T * vel)[0, 0] / 2 + body.inertia * om ** 2 / 2
    rows = []
    for wheel in desc.wheels:
        pos = sp.Matrix([x, y]) + rot * sp.Matrix(wheel.point)
        vel = sp.diff(pos.subs(to_f), t)
        beta = (th + wheel.direction).subs(to_f)
        rows.append(-sp.sin(beta) * vel[0] + sp.cos(beta) * vel[1])
    back = {sp.diff(f, t): v for f, v in zip(funcs, qd, strict=True)}
    back.update(dict(zip(funcs, q, strict=True)))
    T = T.subs(back)
    wq = sp.Matrix([row.subs(back) for row in rows])
    qd_vec = sp.Matrix(qd)
    M = sp.hessian(T, qd_vec)
    h = (M * qd_vec).jacobian(sp.Matrix(q)) * qd_vec - sp.Matrix([sp.diff(T, v) for v in q])
    W = wq.jacobian(qd_vec)
    wdot = wq.jacobian(sp.Matrix(q)) * qd_vec
    params = [p.symbol for p in desc.parameters]
    args = (q, qd, params)
    return (*tuple(sp.lambdify(args, e, 'numpy') for e in (M, h, W, wdot)), len(r))


def _simulate_full(desc, model, path, t1: float):
    fM, fh, fW, fwd, m = _full_equations(desc)
    prm = list(model.parameters.values())

    expr = sp.Matrix(path)
    fn = sp.lambdify(_T, [expr, expr.diff(_T), expr.diff(_T, 2)], 'numpy')

    def shape(t):
        r, rd, rdd = fn(t)
        return (np.asarray(r, dtype=float).ravel(), np.asarray(rd, dtype=float).ravel(),
                np.asarray(rdd, dtype=float).ravel())

    def rhs(t, z):
        g, gd = z[:3], z[3:]
        r, rd, rdd = shape(t)
        q = np.concatenate([g, r])
        qd = np.concatenate([gd, rd])
        M = np.asarray(fM(q, qd, prm), dtype=float)
        h = np.asarray(fh(q, qd, prm), dtype=float).ravel()
        W = np.asarray(fW(q, qd, prm), dtype=float)
        wd = np.asarray(fwd(q, qd, prm), dtype=float).ravel()
        k = W.shape[0]
        K = np.zeros((3 + k, 3 + k))
        K[:3, :3] = M[:3, :3]
        K[:3, 3:] = -W[:, :3].T
        K[3:, :3] = W[:, :3]
        b = np.concatenate([-M[:3, 3:] @ rdd - h[:3], -W[:, 3:] @ rdd - wd])
        sol = np.linalg.solve(K, b)
        return np.concatenate([gd, sol[:3]])

    # A consistent initial velocity: constraint solution plus some motion along the free
    # direction (computed from the full constraint rows, not from the reduction).
    r0, rd0, _ = shape(0.0)
    q0 = np.concatenate([np.zeros(3), r0])
    W0 = np.asarray(fW(q0, np.zeros(3 + m), prm), dtype=float)
    gd0 = np.linalg.lstsq(W0[:, :3], -W0[:, 3:] @ rd0, rcond=None)[0]
    null = np.linalg.svd(W0[:, :3])[2][-1]
    gd0 = gd0 + 0.7 * null
    ts = np.linspace(0.0, t1, 41)
    sol = solve_ivp(rhs, (0.0, t1), np.concatenate([np.zeros(3), gd0]), method='DOP853',
                    rtol=1e-11, atol=1e-12, t_eval=ts)
    assert sol.success, sol.message
    return sol.t, sol.y, shape, fM, prm


@pytest.mark.parametrize(('system_id', 'parameter_set'), [
    *[(sid, None) for sid in sorted(PATHS)], ('vi_snakeboard', 'ch8_robot')])
def test_momentum_equation_matches_full_lagrange(system_id, parameter_set, model_of) -> None:
    if system_id not in available_system_ids():
        pytest.skip(f'catalog module {system_id}.py not present yet')
    desc = get_description(system_id)
    model = model_of(system_id, parameter_set=parameter_set)
    path = PATHS[system_id]
    ts, Y, shape, fM, prm = _simulate_full(desc, model, path, 2.0)
    grp = model.group
    p_full, xi_full, rs, rds = [], [], [], []
    for i, t in enumerate(ts):
        g, gd = Y[:3, i], Y[3:, i]
        r, rd, _ = shape(t)
        q, qd = np.concatenate([g, r]), np.concatenate([gd, rd])
        M = np.asarray(fM(q, qd, prm), dtype=float)
        dL_dgd = M[:3, :] @ qd
        mu = grp.body_to_rates(g).T @ dL_dgd          # dl/dxi
        p_full.append(float(model.Omega(r)[0] @ mu))
        xi_full.append(grp.lifted_action(g) @ gd)
        rs.append(r)
        rds.append(rd)
    p_full = np.array(p_full)

    def reduced_rhs(t, z):
        r, rd, _ = shape(t)
        srr = model.sigma_rr(r)[0]
        srp = model.sigma_rp(r)[0]
        rho_dot = model.rho_dot(r, rd, z[1])[0]   # includes (c . r_dot) rho if c != 0
        return [rd @ srr @ rd + (srp @ rd) * z[0], rho_dot]

    f0 = float(model.integrating_factor(rs[0]))
    red = solve_ivp(reduced_rhs, (0.0, ts[-1]), [p_full[0], f0 * p_full[0]], method='DOP853',
                    rtol=1e-11, atol=1e-12, t_eval=ts)
    assert red.success
    scale = max(1.0, np.abs(p_full).max())
    assert np.abs(red.y[0] - p_full).max() <= 1e-7 * scale
    rho_full = np.array([float(model.integrating_factor(r)) for r in rs]) * p_full
    assert np.abs(red.y[1] - rho_full).max() <= 1e-7 * max(1.0, np.abs(rho_full).max())
    assert np.ptp(p_full) > 1e-3       # the momentum really evolves along this path
    for i in range(0, len(ts), 10):
        xi = model.reconstruct(rs[i], rds[i], red.y[1, i])
        assert np.allclose(xi, xi_full[i], atol=1e-7)


def test_massive_middle_link_has_no_integrating_factor(model_of) -> None:
    """
    Check that with a massive middle link (ch8_robot) sigma_rp is not a gradient.

    The residual c = sigma_rp + d ln f/dr then has a non-zero curl, so no choice of f makes
    it vanish (eq. 5.8 needs an integrating factor); the thesis' model (m_c = j_c = 0) has one.
    """
    if 'vi_snakeboard' not in available_system_ids():
        pytest.skip('catalog module vi_snakeboard.py not present yet')
    thesis = model_of('vi_snakeboard')
    robot = model_of('vi_snakeboard', parameter_set='ch8_robot')
    assert thesis.integrating_factor_exact is True
    assert robot.integrating_factor_exact is False
    h = 1e-5
    r = np.array([0.5, -0.3])
    e1, e2 = np.array([h, 0.0]), np.array([0.0, h])
    for model, curl_zero in ((thesis, True), (robot, False)):
        c = model.momentum_residual
        dc1_d2 = (c(r + e2)[0, 0] - c(r - e2)[0, 0]) / (2 * h)
        dc2_d1 = (c(r + e1)[0, 1] - c(r - e1)[0, 1]) / (2 * h)
        assert (abs(dc1_d2 - dc2_d1) < 1e-7) == curl_zero
