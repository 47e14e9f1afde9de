"""
Printed closed forms of the original snakeboard (Section 7.4.1, eqs. 7.14-7.20) vs derived.

Reference forms are typed from the dissertation with errata 7-10 of "Mixed and purely
dynamic systems" in errata.md.  The printed forms assume J + J_r + 2 J_w = M L^2, so the
random parameters below satisfy it.
"""

from __future__ import annotations

import numpy as np
from numpy import cos, sin

SYSTEM = 'snakeboard'


def printed_mass_matrix(M, L, Jr, Jw) -> np.ndarray:
    """Return M~ of eq. 7.14 (order xi1, xi2, xi3, alpha1, alpha2)."""
    return np.array([[M, 0, 0, 0, 0], [0, M, 0, 0, 0], [0, 0, M * L**2, 0, Jr],
                     [0, 0, 0, 2 * Jw, 0], [0, 0, Jr, 0, Jr]], dtype=float)


def printed_constraints(a1, L) -> tuple[np.ndarray, np.ndarray]:
    """Return omega_xi (7.15) and omega_r (7.16); rows: front, back wheel set."""
    return (np.array([[-sin(a1), cos(a1), L * cos(a1)], [-sin(a1), -cos(a1), L * cos(a1)]]),
            np.zeros((2, 2)))


def printed_momentum(a1, M, L, Jr) -> np.ndarray:
    """Return the coefficients of (xi1, xi2, xi3, a1_dot, a2_dot) in p of eq. 7.17."""
    return np.array([L * M / np.tan(a1), 0.0, L**2 * M, 0.0, Jr])


def printed_A(a1, M, L, Jr) -> np.ndarray:
    """Return the mixed connection of eq. 7.18."""
    return Jr / (M * L**2) * np.array([[0.0, L / 2 * sin(2 * a1)], [0.0, 0.0],
                                       [0.0, sin(a1)**2]])


def printed_Gamma(a1, M, L) -> np.ndarray:
    """Return Gamma of eq. 7.19."""
    return np.array([L / 2 * sin(2 * a1), 0.0, sin(a1)**2]) / (M * L**2)


def printed_momentum_equation(a1, Jr) -> tuple[np.ndarray, np.ndarray]:
    """Return (sigma_rp, sigma_rr) of p_dot = -cot a1 a1_dot p + J_r cot a1 a1_dot a2_dot."""
    cot = 1 / np.tan(a1)
    return np.array([-cot, 0.0]), np.array([[0.0, Jr * cot / 2], [Jr * cot / 2, 0.0]])


def printed_Sigma(a1, Jr, corrected: bool = True) -> np.ndarray:
    """Return Sigma of eq. 7.20; erratum 7 flips the printed sign -J_r/2 to +J_r/2."""
    sign = 1.0 if corrected else -1.0
    return sign * Jr / 2 * np.array([[0.0, cos(a1)], [cos(a1), 0.0]])


def printed_heights(a1, M, L, Jr) -> np.ndarray:
    """Return F1, F2, F3 of Section 7.4.1."""
    return np.array([Jr / (M * L) * cos(2 * a1), 0.0 * a1, Jr / (M * L**2) * sin(2 * a1)])


def printed_gammas(a1, M, L) -> np.ndarray:
    """Return G1, G2, G3 of Section 7.4.1 (Gamma / h with h = sin a1)."""
    return np.array([cos(a1) / (M * L), 0.0 * a1, sin(a1) / (M * L**2)])


def _params(rng: np.random.Generator) -> dict[str, float]:
    """Return random parameters with J + J_r + 2 J_w = M L^2 (the thesis' assumption)."""
    M, L = rng.uniform(0.5, 2.0, 2)
    Jr, Jw = rng.uniform(0.05, 0.3, 2) * M * L**2
    return {'M': float(M), 'L': float(L), 'J': float(M * L**2 - Jr - 2 * Jw),
            'J_r': float(Jr), 'J_w': float(Jw)}


def _regular(r) -> bool:
    """Return True away from sin a1 = 0 (normalisation) and cos a1 = 0 (singular)."""
    return abs(sin(2 * r[0])) > 0.2


def _shapes(rng, tools):
    """Return shapes away from sin a1 = 0 (normalisation) and cos a1 = 0 (singular)."""
    return tools.random_shapes(rng, 2, keep=_regular)


def test_classification(reduced) -> None:
    """Section 7.4.1: two constraints on SE(2), a 2-D base: mixed."""
    rm = reduced(SYSTEM)
    assert (rm.system_type, rm.l, rm.m, rm.k) == ('mixed', 3, 2, 2)


def test_mass_matrix(reduced, evaluator, tools) -> None:
    """Eq. 7.14: the constant reduced mass matrix (erratum 8: correct)."""
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(7410)
    worst = 0.0
    for r in tools.random_shapes(rng, 2):
        p = _params(rng)
        worst = max(worst, tools.rel_error(ev(rm.mass_matrix, r, p),
                                           printed_mass_matrix(p['M'], p['L'], p['J_r'],
                                                               p['J_w'])))
    assert worst < tools.REL_TOL


def test_constraints(checks, tools) -> None:
    """Eqs. 7.15-7.16: each wheel set's derived row is parallel to the printed one."""
    worst = checks.constraint_rows(SYSTEM, 7411, _params,
                                   lambda r, p: printed_constraints(r[0], p['L']))
    assert worst < tools.REL_TOL


def test_generalized_momentum(checks, tools) -> None:
    """Eq. 7.17: p = L M cot a1 xi1 + L^2 M xi3 + J_r a2_dot (Omega = (L cot a1, 0, 1))."""
    worst = checks.momentum(
        SYSTEM, 7412, _params, lambda r, p: [p['L'] / np.tan(r[0]), 0.0, 1.0],
        lambda r, p: printed_momentum(r[0], p['M'], p['L'], p['J_r']), keep=_regular)
    assert max(worst) < tools.REL_TOL


def test_connection_and_gamma(reduced, evaluator, tools) -> None:
    """Eqs. 7.18-7.19: A and Gamma (erratum 8: correct)."""
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(7413)
    worst_A = worst_G = 0.0
    for r in _shapes(rng, tools):
        p = _params(rng)
        worst_A = max(worst_A, tools.rel_error(ev(rm.A, r, p),
                                               printed_A(r[0], p['M'], p['L'], p['J_r'])))
        worst_G = max(worst_G, tools.rel_error(ev(rm.Gamma, r, p)[:, 0],
                                               printed_Gamma(r[0], p['M'], p['L'])))
    assert worst_A < tools.REL_TOL
    assert worst_G < tools.REL_TOL


def test_momentum_equation(reduced, evaluator, tools) -> None:
    """The printed p equation p_dot = -cot a1 a1_dot p + J_r cot a1 a1_dot a2_dot (erratum 7)."""
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    assert rm.sigma_pp == 0
    rng = np.random.default_rng(7414)
    worst = 0.0
    for r in _shapes(rng, tools):
        p = _params(rng)
        rp, rr = printed_momentum_equation(r[0], p['J_r'])
        worst = max(worst, tools.rel_error(ev(rm.sigma_rp, r, p).ravel(), rp),
                    tools.rel_error(ev(rm.sigma_rr, r, p), rr))
    assert worst < tools.REL_TOL


def test_scaled_momentum(reduced, evaluator, tools) -> None:
    """
    Erratum 7: with h = sin a1, rho_dot = +(J_r/2) r_dot^T [[0, cos], [cos, 0]] r_dot.

    Normalisation-free: Gamma_bar * Sigma equals G * Sigma_printed with the corrected sign
    (G = Gamma/h, the printed gamma functions) and the opposite of the literal (7.20); f/h
    is one constant.
    """
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(7415)
    p = _params(rng)
    worst, literal, ratios = 0.0, 0.0, []
    for r in _shapes(rng, tools):
        Gb = ev(rm.Gamma_bar, r, p).ravel()
        S = ev(rm.Sigma, r, p)
        product = np.einsum('i,jk->ijk', Gb, S)
        G = printed_gammas(r[0], p['M'], p['L'])
        expected = np.einsum('i,jk->ijk', G, printed_Sigma(r[0], p['J_r']))
        wrong = np.einsum('i,jk->ijk', G, printed_Sigma(r[0], p['J_r'], corrected=False))
        worst = max(worst, tools.rel_error(product, expected))
        literal = max(literal, tools.rel_error(product, wrong))
        ratios.append(float(ev(rm.f, r, p)) / sin(r[0]))
    assert worst < tools.REL_TOL
    assert literal > 1.0
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-10)


def test_height_functions(compiled, reduced, evaluator, tools) -> None:
    """Section 7.4.1: F1 = J_r cos 2a1/(M L), F2 = 0, F3 = J_r sin 2a1/(M L^2)."""
    model = compiled(SYSTEM)
    rng = np.random.default_rng(7416)
    r = _shapes(rng, tools).T
    assert tools.rel_error(model.height(r), printed_heights(r[0], 1.0, 1.0, 0.5)) \
        < tools.REL_TOL
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    worst = 0.0
    for x in _shapes(rng, tools)[:10]:
        p = _params(rng)
        worst = max(worst, tools.rel_error(ev(rm.height, x, p)[:, 0],
                                           printed_heights(x[0], p['M'], p['L'], p['J_r'])))
    assert worst < tools.REL_TOL


def test_gamma_functions(compiled, tools) -> None:
    """G = Gamma/sin a1 up to the constant of f (erratum 8); G2 = 0 identically (erratum 10)."""
    model = compiled(SYSTEM)
    rng = np.random.default_rng(7417)
    r = _shapes(rng, tools).T
    G = model.gamma(r)
    expected = printed_gammas(r[0], 1.0, 1.0)
    c = G[0, 0] / expected[0, 0]
    assert tools.rel_error(G, c * expected) < tools.REL_TOL
    assert np.all(G[1] == 0) or np.max(np.abs(G[1])) < 1e-14


def test_singular_shapes(compiled) -> None:
    """
    Erratum 9: alpha1 = +-pi/2 (any alpha2) is singular.

    sin a1 = 0 is not (only the normalisation of Omega is), and rho, Gamma_bar, Sigma stay
    finite there.
    """
    model = compiled(SYSTEM)
    a2 = np.linspace(-3.0, 3.0, 7)
    for a1 in (np.pi / 2, -np.pi / 2):
        assert np.all(model.is_singular(np.stack([np.full_like(a2, a1), a2])))
    regular = np.stack([np.array([0.0, 0.0, 0.4, -1.2, np.pi]), np.array([0.0, 1.0, 2.0, -1.0,
                                                                         0.5])])
    assert not np.any(model.is_singular(regular))
    assert np.all(np.isfinite(model.Gamma_bar(regular)))
    assert np.all(np.isfinite(model.Sigma(regular)))


def test_reconstruction(compiled, tools) -> None:
    """
    Compare xi and rho_dot for given (r, r_dot, p) against the printed forms (erratum 7).

    With the thesis' p (eq. 7.17), rho = f p and xi = -A r_dot + Gamma p (eqs. 7.18-7.19);
    rho_dot = c (J_r/2) r_dot^T [[0, cos], [cos, 0]] r_dot with c = f / sin a1 the constant.
    """
    model = compiled(SYSTEM)
    rng = np.random.default_rng(7418)
    r = _shapes(rng, tools).T
    r_dot = rng.normal(size=r.shape)
    p = rng.normal(size=r.shape[1])
    f = model.integrating_factor(r)
    xi = model.reconstruct(r, r_dot, f * p)
    expected = np.stack([
        -printed_A(a1, 1.0, 1.0, 0.5) @ rd + printed_Gamma(a1, 1.0, 1.0) * pk
        for a1, rd, pk in zip(r[0], r_dot.T, p, strict=True)], axis=-1)
    assert tools.rel_error(xi, expected) < tools.REL_TOL
    c = f / sin(r[0])
    np.testing.assert_allclose(c, c[0], rtol=1e-10)
    rho_dot = model.rho_dot(r, r_dot)[0]
    printed = np.array([rd @ printed_Sigma(a1, 0.5) @ rd
                        for a1, rd in zip(r[0], r_dot.T, strict=True)])
    assert tools.rel_error(rho_dot, c * printed) < tools.REL_TOL
