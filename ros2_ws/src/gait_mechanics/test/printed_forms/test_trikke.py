"""
Printed closed forms of the simplified Trikke (Section 7.3, eqs. 7.5-7.12) vs the derived.

Reference forms are typed from the dissertation with errata 2-6 of "Mixed and purely dynamic
systems" in errata.md.  Eqs. 7.5-7.8 are printed for general parameters; eqs. 7.9-7.12 and
Delta in the lambdas (M_L = lambda_M, J_L = lambda_J, L = lambda_L, M_R = J_R = R = 1).
"""

from __future__ import annotations

import numpy as np
from numpy import cos, sin, sqrt

SYSTEM = 'trikke'


def printed_blocks(a, ML, JL, L, MR, JR, R) -> tuple[np.ndarray, ...]:
    """Return I, IA, m of eqs. 7.5-7.6."""
    c, s = cos(a), sin(a)
    I_lock = np.array([
        [ML + MR, 0.0, -(R * s * MR)],
        [0.0, ML + MR, (L + R * c) * MR],
        [-(R * s * MR), (L + R * c) * MR, JL + JR + L**2 * MR + R**2 * MR + 2 * L * R * c * MR],
    ])
    IA = np.array([[-(R * s * MR)], [R * c * MR], [JR + R**2 * MR + L * R * c * MR]])
    m = np.array([[JR + R**2 * MR]])
    return I_lock, IA, m


def printed_constraints(a, L, R) -> tuple[np.ndarray, np.ndarray]:
    """Return omega_xi, omega_r of eq. 7.7 (rows: wheel of link L, wheel of link R)."""
    return (np.array([[0.0, 1.0, 0.0], [-sin(a), cos(a), R + L * cos(a)]]),
            np.array([[0.0], [R]]))


def printed_momentum(a, ML, JL, L, MR, JR, R) -> np.ndarray:
    """Return the coefficients of (xi1, xi2, xi3, alpha1_dot) in p of eq. 7.8."""
    return np.array([L / np.tan(a) * (ML + MR) + R / sin(a) * (2 * ML + MR + cos(2 * a) * MR) / 2,
                     (L + R * cos(a)) * MR,
                     JL + JR + L**2 * MR + L * R * cos(a) * MR,
                     JR])


def printed_Da(a, lM, lJ, lL):
    """Return D_a of eq. 7.11."""
    return 2 * (1 + sin(a)**2 * lJ + 2 * cos(a) * lL + lL**2 + (1 + cos(a) * lL)**2 * lM)


def printed_A(a, lM, lJ, lL) -> np.ndarray:
    """Return the mixed connection A of eq. 7.9 (a column, m = 1)."""
    return np.array([-2 * sin(a) * (lJ + lL**2), 0.0 * a,
                     2 * (1 + cos(a) * lL) * (1 + lM)]) / printed_Da(a, lM, lJ, lL)


def printed_Gamma(a, lM, lJ, lL, corrected: bool = True) -> np.ndarray:
    """Return Gamma of eq. 7.10; erratum 2 doubles its third component."""
    third = 2 * sin(a)**2 if corrected else sin(a)**2
    return np.array([2 * sin(a) * (1 + cos(a) * lL), 0.0 * a, third]) / printed_Da(a, lM, lJ, lL)


def printed_momentum_equation(a, lM, lJ, lL) -> tuple[float, float]:
    """Return (coefficient of a_dot p, coefficient of a_dot^2) of the printed p equation."""
    c, s = cos(a), sin(a)
    Da = printed_Da(a, lM, lJ, lL)
    rp = -(2 * c + lL * (3 + cos(2 * a) + 2 * c * lL)) * (1 + lM) / (s * Da)
    rr = (2 * lL * (1 + lM - s**2 * lL**2 * lM + c * lL * (1 + lM)) / (s * Da)
          - lJ * (2 * c * (1 + lM) + lL * (1 + cos(2 * a) + 2 * lM)) / (s * Da))
    return rp, rr


def printed_h(a, lM, lJ, lL):
    """Return the integrating factor h = sin a1 / sqrt(D_a)."""
    return sin(a) / sqrt(printed_Da(a, lM, lJ, lL))


def printed_sigma(a, lM, lJ, lL, corrected: bool = True):
    """Return sigma(a1) = D_a^(3/2) rho_dot / a1_dot^2 of eq. 7.12 (erratum 3 reading)."""
    c, s = cos(a), sin(a)
    tail = lL * (2 + (2 - 2 * s**2 * lL**2) * lM - lJ * (1 + cos(2 * a) + 2 * lM))
    if corrected:
        return 2 * c * (lL**2 - lJ) * (1 + lM) + tail
    return 2 * c * (-lJ + lL**2) * (1 + lM) + lL + tail


def printed_Sigma(a, lM, lJ, lL, corrected: bool = True):
    """Return Sigma = sigma / D_a^(3/2) (eq. 7.12)."""
    return printed_sigma(a, lM, lJ, lL, corrected) / printed_Da(a, lM, lJ, lL) ** 1.5


def printed_Gamma_bar(a, lM, lJ, lL) -> np.ndarray:
    """Return Gamma_bar = (sqrt(D_a)/sin a1) Gamma, with erratum 2."""
    Da = printed_Da(a, lM, lJ, lL)
    return np.array([2 * (1 + lL * cos(a)), 0.0 * a, 2 * sin(a)]) / sqrt(Da)


def printed_Delta(lM, lJ, lL):
    """Return the printed discriminant Delta of Section 7.3."""
    return ((lJ - lL**2)**2 * (1 + lM)**2
            + 4 * lL**2 * (-lJ + lL**2 * lM) * (-1 + (-1 + lJ + lL**2) * lM))


def erratum_abc(lM, lJ, lL) -> tuple[float, float, float]:
    """Return erratum 4's (a, b, c) of sigma = a cos^2 a1 + b cos a1 + c."""
    return (-2 * lL * (lJ - lL**2 * lM), -2 * (lJ - lL**2) * (1 + lM),
            -2 * lL * (lJ * lM + lL**2 * lM - lM - 1))


def _general_params(rng: np.random.Generator) -> dict[str, float]:
    v = rng.uniform(0.3, 3.0, 6)
    return dict(zip(('M_L', 'J_L', 'L', 'M_R', 'J_R', 'R'), map(float, v), strict=True))


def _lambda_params(rng: np.random.Generator) -> dict[str, float]:
    lM, lJ, lL = rng.uniform(0.2, 3.0, 3)
    return {'M_L': float(lM), 'J_L': float(lJ), 'L': float(lL), 'M_R': 1.0, 'J_R': 1.0,
            'R': 1.0}


def _lams(p: dict[str, float]) -> tuple[float, float, float]:
    return p['M_L'], p['J_L'], p['L']


def _regular(r) -> bool:
    """Return True away from sin a1 = 0 (Omega's normalisation singularity)."""
    return abs(sin(r[0])) > 0.1


def _shapes(rng, tools):
    """Return 50 shapes away from sin a1 = 0 (Omega's normalisation singularity)."""
    return tools.random_shapes(rng, 1, keep=_regular)


def test_classification(reduced) -> None:
    """Section 7.3: two constraints on SE(2), a 1-D base: purely dynamic (one momentum)."""
    rm = reduced(SYSTEM)
    assert (rm.system_type, rm.l, rm.m, rm.k) == ('purely_dynamic', 3, 1, 2)


def test_mass_matrix_blocks(checks, tools) -> None:
    """Eqs. 7.5-7.6: I, IA and m for random parameters."""
    worst = checks.mass_blocks(SYSTEM, 7310, _general_params,
                               lambda r, p: printed_blocks(r[0], *p.values()))
    assert worst < tools.REL_TOL


def test_constraints(checks, tools) -> None:
    """Eq. 7.7: each wheel's derived constraint row is parallel to the printed one."""
    worst = checks.constraint_rows(SYSTEM, 7311, _general_params,
                                   lambda r, p: printed_constraints(r[0], p['L'], p['R']))
    assert worst < tools.REL_TOL


def test_generalized_momentum(checks, tools) -> None:
    """Eq. 7.8: p = Omega (I xi + IA a1_dot) with Omega = ((R + L cos a1)/sin a1, 0, 1)."""
    worst = checks.momentum(
        SYSTEM, 7312, _general_params,
        lambda r, p: [(p['R'] + p['L'] * cos(r[0])) / sin(r[0]), 0.0, 1.0],
        lambda r, p: printed_momentum(r[0], *p.values()), keep=_regular)
    assert max(worst) < tools.REL_TOL


def test_connection_and_gamma(reduced, evaluator, tools) -> None:
    """
    Eq. 7.9 (A) and eq. 7.10 (Gamma) with D_a of eq. 7.11, for random lambdas.

    Erratum 2: Gamma's third component is 2 sin^2 a1 / D_a (printed: sin^2 a1 / D_a).
    """
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(7313)
    worst_A = worst_G = 0.0
    literal_ratio = []
    for r in _shapes(rng, tools):
        p = _lambda_params(rng)
        worst_A = max(worst_A, tools.rel_error(ev(rm.A, r, p)[:, 0],
                                               printed_A(r[0], *_lams(p))))
        G = ev(rm.Gamma, r, p)[:, 0]
        worst_G = max(worst_G, tools.rel_error(G, printed_Gamma(r[0], *_lams(p))))
        literal_ratio.append(G[2] / printed_Gamma(r[0], *_lams(p), corrected=False)[2])
    assert worst_A < tools.REL_TOL
    assert worst_G < tools.REL_TOL
    np.testing.assert_allclose(literal_ratio, 2.0, rtol=1e-10)


def test_compiled_connection_at_defaults(compiled, tools) -> None:
    """Eq. 7.9 at the thesis' parameters (1/3, 3, 2) through load_model."""
    model = compiled(SYSTEM)
    rng = np.random.default_rng(7314)
    a = tools.random_shapes(rng, 1)[:, 0]
    A = model.A(a[None, :])
    assert A.shape == (3, 1, tools.N_SHAPES)
    assert tools.rel_error(A[:, 0, :], printed_A(a, 1 / 3, 3.0, 2.0)) < tools.REL_TOL


def test_momentum_equation(reduced, evaluator, tools) -> None:
    """The printed p equation: p_dot = c_rp a1_dot p + c_rr a1_dot^2, no p^2 term."""
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    assert rm.sigma_pp == 0
    rng = np.random.default_rng(7315)
    worst_rp = worst_rr = 0.0
    for r in _shapes(rng, tools):
        p = _lambda_params(rng)
        rp, rr = printed_momentum_equation(r[0], *_lams(p))
        worst_rp = max(worst_rp, tools.rel_error(ev(rm.sigma_rp, r, p).ravel(), [rp]))
        worst_rr = max(worst_rr, tools.rel_error(ev(rm.sigma_rr, r, p).ravel(), [rr]))
    assert worst_rp < tools.REL_TOL
    assert worst_rr < tools.REL_TOL


def test_integrating_factor_and_scaled_momentum(reduced, evaluator, tools) -> None:
    """
    Check h = sin a1/sqrt(D_a), eq. 7.12 and Gamma_bar, up to the free constant of f.

    Erratum 3: (7.12) has one numerator (the printed first line's trailing '+ lambda_L' is a
    line-break artefact); erratum 2: Gamma_bar = (2(1 + lambda_L cos a1), 0, 2 sin a1)/sqrt(D_a).
    The invariant product Gamma_bar * Sigma is compared directly; f/h, Sigma/Sigma_printed
    and Gamma_bar_printed/Gamma_bar must each be one constant.
    """
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(7316)
    for _ in range(3):
        p = _lambda_params(rng)
        lams = _lams(p)
        f_ratio, s_ratio, g_ratio = [], [], []
        worst, literal = 0.0, 0.0
        for r in _shapes(rng, tools):
            f = float(ev(rm.f, r, p))
            S = float(ev(rm.Sigma, r, p).ravel()[0])
            Gb = ev(rm.Gamma_bar, r, p).ravel()
            f_ratio.append(f / printed_h(r[0], *lams))
            s_ratio.append(S / printed_Sigma(r[0], *lams))
            g_ratio.append(printed_Gamma_bar(r[0], *lams)[[0, 2]] / Gb[[0, 2]])
            product = printed_Gamma_bar(r[0], *lams) * printed_Sigma(r[0], *lams)
            worst = max(worst, tools.rel_error(Gb * S, product))
            literal_product = printed_Gamma_bar(r[0], *lams) * printed_Sigma(
                r[0], *lams, corrected=False)
            literal = max(literal, tools.rel_error(Gb * S, literal_product))
        assert worst < tools.REL_TOL
        assert literal > 1e-3
        for ratios in (f_ratio, s_ratio, np.ravel(g_ratio)):
            np.testing.assert_allclose(ratios, ratios[0], rtol=1e-10)


def test_discriminant(reduced, evaluator, tools) -> None:
    """
    Erratum 4: sigma = a cos^2 + b cos + c with erratum 4's a, b, c; printed Delta = (b^2-4ac)/4.

    sigma is recovered from the derived Sigma as Sigma D_a^(3/2) (up to the constant of f),
    fitted exactly by a quadratic in cos a1; its discriminant over 4 is the printed Delta
    times the square of that constant.  Delta < 0 at (1/3, 3, 2).
    """
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(7317)
    for p in ({'M_L': 1 / 3, 'J_L': 3.0, 'L': 2.0, 'M_R': 1.0, 'J_R': 1.0, 'R': 1.0},
              _lambda_params(rng), _lambda_params(rng)):
        lams = _lams(p)
        a = _shapes(rng, tools)[:, 0]
        sigma = np.array([float(ev(rm.Sigma, [x], p).ravel()[0]) for x in a]) \
            * printed_Da(a, *lams) ** 1.5
        V = np.stack([np.cos(a) ** 2, np.cos(a), np.ones_like(a)], axis=1)
        coef, *_ = np.linalg.lstsq(V, sigma, rcond=None)
        assert tools.rel_error(V @ coef, sigma) < tools.REL_TOL
        k = coef / np.array(erratum_abc(*lams))
        np.testing.assert_allclose(k, k[0], rtol=1e-9)
        disc = (coef[1] ** 2 - 4 * coef[0] * coef[2]) / 4
        np.testing.assert_allclose(disc, printed_Delta(*lams) * k[0] ** 2, rtol=1e-9)
    assert printed_Delta(1 / 3, 3.0, 2.0) < 0


def test_gamma_functions(compiled) -> None:
    """
    Check the gamma-function claims of Section 7.3 (with erratum 2).

    G1 is even about 0 with zeros at +-2pi/3, G3 odd with zeros at k pi, G2 = 0; the height
    functions vanish (m = 1).
    """
    model = compiled(SYSTEM)
    a = np.linspace(-2.8, 2.8, 57)
    G = model.gamma(a[None, :])
    Gm = model.gamma(-a[None, :])
    np.testing.assert_allclose(Gm[0], G[0], rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(Gm[2], -G[2], rtol=1e-10, atol=1e-14)
    assert np.all(np.abs(G[1]) < 1e-14)
    zeros = model.gamma(np.array([[2 * np.pi / 3, -2 * np.pi / 3, 0.0, np.pi]]))
    assert np.all(np.abs(zeros[0, :2]) < 1e-12)
    assert np.all(np.abs(zeros[2, 2:]) < 1e-12)
    assert np.max(np.abs(G)) > 0.1
    height = model.height(a[None, :])
    assert height is None or np.all(np.asarray(height) == 0)


def test_singular_shapes(compiled) -> None:
    """
    Erratum 6: no singular shapes for lambda_L = 2; with L = R, a1 = pi is singular.

    Not even at sin a1 = 0, where only the normalisation of Omega is singular.
    """
    model = compiled(SYSTEM)
    a = np.concatenate([np.linspace(-np.pi, np.pi, 73), [0.0, np.pi, -np.pi]])
    assert not np.any(model.is_singular(a[None, :]))
    assert np.all(np.isfinite(model.Gamma_bar(a[None, :])))
    assert np.all(np.isfinite(model.Sigma(a[None, :])))
    equal = compiled(SYSTEM, {'L': 1.0})
    assert np.all(equal.is_singular(np.array([[np.pi, -np.pi]])))
    assert not np.any(equal.is_singular(np.array([[0.0, 1.0, 2.0, -2.5]])))


def test_reconstruction(compiled, tools) -> None:
    """
    Compare xi and rho_dot for given (r, r_dot, p) against the printed forms (errata 2 and 3).

    With the thesis' p (Omega of eq. 7.8), rho = f p and xi = -A r_dot + Gamma p (eqs.
    7.9-7.10); rho_dot = c Sigma_printed a1_dot^2 with c = f/h the free constant.
    """
    model = compiled(SYSTEM)
    lams = (1 / 3, 3.0, 2.0)
    rng = np.random.default_rng(7318)
    a = _shapes(rng, tools)[:, 0]
    a_dot = rng.normal(size=a.size)
    p = rng.normal(size=a.size)
    f = model.integrating_factor(a[None, :])
    xi = model.reconstruct(a[None, :], a_dot[None, :], f * p)
    expected = -printed_A(a, *lams) * a_dot + printed_Gamma(a, *lams) * p
    assert tools.rel_error(xi, expected) < tools.REL_TOL
    c = f / printed_h(a, *lams)
    np.testing.assert_allclose(c, c[0], rtol=1e-10)
    rho_dot = model.rho_dot(a[None, :], a_dot[None, :])[0]
    assert tools.rel_error(rho_dot, c * printed_Sigma(a, *lams) * a_dot**2) < tools.REL_TOL
