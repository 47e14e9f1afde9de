"""
Printed closed forms of the variable inertia snakeboard (Section 7.4.2, Table 7.11) vs derived.

Reference forms are typed from the dissertation with errata 13-18 and 22 of "Mixed and
purely dynamic systems" in errata.md.  The thesis' model has a massless middle link
(m_c = j_c = 0) and j = m R^2; the random parameters below keep both.
"""

from __future__ import annotations

import numpy as np
from numpy import cos, sin

SYSTEM = 'vi_snakeboard'


def printed_blocks(a1, a2, m, L, R) -> tuple[np.ndarray, ...]:
    """Return I, IA, m of Section 7.4.2 in erratum 13's reading."""
    c1, c2, s1, s2 = cos(a1), cos(a2), sin(a1), sin(a2)
    I_lock = m * R * np.array([
        [2 / R, 0.0, -s1 + s2],
        [0.0, 2 / R, c1 - c2],
        [-s1 + s2, c1 - c2, 2 * ((L**2 + 2 * R**2) / R + L * (c1 + c2))],
    ])
    IA = m * R * np.array([[-s1, s2], [c1, -c2], [2 * R + L * c1, 2 * R + L * c2]])
    mm = np.array([[2 * m * R**2, 0.0], [0.0, 2 * m * R**2]])
    return I_lock, IA, mm


def printed_constraints(a1, a2, L, R) -> tuple[np.ndarray, np.ndarray]:
    """Return omega_xi (7.21) and omega_r (7.22); rows: front, back wheel set."""
    return (np.array([[-sin(a1), cos(a1), R + L * cos(a1)],
                      [sin(a2), -cos(a2), R + L * cos(a2)]]),
            np.array([[R, 0.0], [0.0, R]]))


def printed_Omega(a1, a2, L, R) -> np.ndarray:
    """Return the thesis' Omega = (w1 x w2) / sin(a1 - a2), w_i the rows of (7.21)."""
    w1, w2 = printed_constraints(a1, a2, L, R)[0]
    return np.cross(w1, w2) / sin(a1 - a2)


def printed_momentum(a1, a2, m, L, R) -> np.ndarray:
    """Return the coefficients of (xi1, xi2, xi3, a1_dot, a2_dot) in p (7.23, Table 7.11)."""
    p1 = (3 * R * cos(a1) + R * cos(a1 - 2 * a2) + 4 * L * cos(a1 - a2)
          + R * cos(2 * a1 - a2) + 3 * R * cos(a2) + 4 * L * cos(a1 + a2))
    p2 = (3 * R * sin(a1) - R * sin(a1 - 2 * a2) + R * sin(2 * a1 - a2) + 3 * R * sin(a2)
          + 4 * L * sin(a1 + a2))
    p3 = 2 * sin(a1 - a2) * (2 * (L**2 + R**2) + L * R * cos(a1) + L * R * cos(a2))
    pa = 2 * sin(a1 - a2) * R**2
    return m * np.array([p1, p2, p3, pa, pa]) / (2 * sin(a1 - a2))


def printed_A_numerators(a1, a2, L, R) -> np.ndarray:
    """Return Table 7.11's A^i_j; the third row is (A^3_1, A^3_2) (erratum 14)."""
    c1, c2, s1, s2 = cos(a1), cos(a2), sin(a1), sin(a2)
    A11 = (-2 * ((L**2 + R**2 + 2 * L * R * c2 + L**2 * cos(2 * a2)) * s1)
           - 2 * (R * (R + L * (c1 + c2)) * s2))
    A12 = (2 * (R * (R + L * (c1 + c2)) * s1)
           + 2 * ((L**2 + R**2 + 2 * L * R * c1 + L**2 * cos(2 * a1)) * s2))
    A21 = (2 * R * c2 * (R + L * c2)
           + c1 * (3 * L**2 + 2 * R**2 + 6 * L * R * c2 + L**2 * cos(2 * a2))
           - L**2 * s1 * sin(2 * a2))
    A22 = (-2 * L * R * c1**2 - (3 * L**2 + 2 * R**2) * c2 - 2 * R * c1 * (R + 3 * L * c2)
           - L**2 * cos(2 * a1 + a2))
    A31 = 3 * L * c1 + L * cos(a1 - 2 * a2) + 2 * R * (1 + cos(a1 - a2))
    A32 = 2 * R + 2 * R * cos(a1 - a2) + L * cos(2 * a1 - a2) + 3 * L * c2
    return np.array([[A11, A12], [A21, A22], [A31, A32]])


def printed_Da(a1, a2, L, R):
    """Return D_a of Table 7.11."""
    return (R * (2 * (L**2 + R**2) + 3 * L * R * cos(a1) + L**2 * cos(2 * a1)
                 + L**2 * cos(2 * a2))
            + R**2 * (2 * R * cos(a1 - a2)
                      + L * (cos(a1 - 2 * a2) + cos(2 * a1 - a2) + 3 * cos(a2))))


def printed_A(a1, a2, L, R, corrected: bool = True) -> np.ndarray:
    """Return A of (7.24): R^2/(2 D_a) [A^i_j] (erratum 15); printed: 1/(2 D_a) [A^i_j]."""
    scale = R**2 if corrected else 1.0
    return scale / (2 * printed_Da(a1, a2, L, R)) * printed_A_numerators(a1, a2, L, R)


def printed_Sigma_bar(a1, a2, L, R, corrected: bool = True) -> np.ndarray:
    """Return Table 7.11's Sigma_bar; erratum 16 flips the sign of R^2 sin 2a2 in Sigma_11."""
    c1, c2, s1, s2 = cos(a1), cos(a2), sin(a1), sin(a2)
    sign = -1.0 if corrected else 1.0
    S11 = (2 * R * c1 * ((R + L * c2) * (3 + cos(2 * a2)) + 2 * (R + 2 * L * c2) * s1 * s2)
           + 2 * s1 * (-2 * ((2 * L**2 + R**2) * c2 + L * R * (2 + cos(2 * a2))) * s1)
           - 2 * s1 * (2 * L * R * s2**3 + sign * R**2 * sin(2 * a2)))
    S12 = -4 * (c1 - c2) * (R * (R + L * (c1 + c2)) - L**2 * s1 * s2)
    S22 = (-2 * (R * (R + L * c1) * (3 + cos(2 * a1)) * c2)
           - 4 * R * s1 * (R * c2 + c1 * (R + 2 * L * c2) - L * s1**2) * s2
           + 4 * ((2 * L**2 + R**2) * c1 + L * R * (2 + cos(2 * a1))) * s2**2)
    return np.array([[S11, S12], [S12, S22]])


def printed_Sigma(a1, a2, m, L, R, corrected: bool = True) -> np.ndarray:
    """Return Sigma of (7.25): 2 m R / D_a^(3/2) Sigma_bar (D_s = D_a^(3/2))."""
    Sigma_bar = printed_Sigma_bar(a1, a2, L, R, corrected)
    return 2 * m * R / printed_Da(a1, a2, L, R) ** 1.5 * Sigma_bar


def _params(rng: np.random.Generator) -> dict[str, float]:
    """Return random thesis parameters: j = m R^2, massless middle link."""
    m, L, R = (float(v) for v in rng.uniform(0.5, 2.0, 3))
    return {'m': m, 'j': m * R**2, 'L': L, 'R': R, 'm_c': 0.0, 'j_c': 0.0}


def _regular(r) -> bool:
    """Return True away from a1 = a2 (normalisation) and the singular points."""
    return abs(sin(r[0] - r[1])) > 0.2 and abs(sin(r[0] + r[1])) + abs(cos(r[0])) > 0.3


def test_classification(reduced) -> None:
    """Section 7.4.2: two constraints on SE(2), a 2-D base: mixed."""
    rm = reduced(SYSTEM)
    assert (rm.system_type, rm.l, rm.m, rm.k) == ('mixed', 3, 2, 2)


def test_mass_matrix_blocks(checks, tools) -> None:
    """Erratum 13: the consistent reading of the OCR-garbled I, IA and m."""
    worst = checks.mass_blocks(SYSTEM, 7420, _params,
                               lambda r, p: printed_blocks(r[0], r[1], p['m'], p['L'], p['R']))
    assert worst < tools.REL_TOL


def test_constraints(checks, tools) -> None:
    """Eqs. 7.21-7.22: each wheel's derived constraint row is parallel to the printed one."""
    worst = checks.constraint_rows(
        SYSTEM, 7421, _params, lambda r, p: printed_constraints(r[0], r[1], p['L'], p['R']))
    assert worst < tools.REL_TOL


def test_generalized_momentum(checks, tools) -> None:
    """
    Omega = (w1 x w2)/sin(a1 - a2) and p of (7.23) with Table 7.11's p_xi, p_alpha.

    Erratum 13: correct once I and IA are read consistently.
    """
    worst_O, worst_p = checks.momentum(
        SYSTEM, 7422, _params, lambda r, p: printed_Omega(r[0], r[1], p['L'], p['R']),
        lambda r, p: printed_momentum(r[0], r[1], p['m'], p['L'], p['R']), keep=_regular)
    assert worst_O < tools.REL_TOL
    assert worst_p < tools.REL_TOL


def test_connection(compiled, tools) -> None:
    """
    Errata 14-15: A = R^2/(2 D_a) [A^i_j] with the third row (A^3_1, A^3_2), any R.

    The printed prefactor 1/(2 D_a) is right only for R = 1 (then the ratio is R^2).
    Compiled evaluators at five random parameter sets, ten shapes each.
    """
    rng = np.random.default_rng(7423)
    worst = 0.0
    for _ in range(5):
        p = _params(rng)
        model = compiled(SYSTEM, p)
        r = tools.random_shapes(rng, 2, count=10, keep=_regular).T
        A = model.A(r)
        worst = max(worst, tools.rel_error(A, printed_A(r[0], r[1], p['L'], p['R'])))
        literal = printed_A(r[0], r[1], p['L'], p['R'], corrected=False)
        np.testing.assert_allclose(A, p['R'] ** 2 * literal, rtol=1e-9, atol=1e-12)
    assert worst < tools.REL_TOL


def test_denominator(reduced, evaluator, tools) -> None:
    """Erratum 15: D_a = R^2 D with D = W I W^T/(2 m R), W = w1 x w2 of the printed rows."""
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(7424)
    worst = 0.0
    for r in tools.random_shapes(rng, 2):
        p = _params(rng)
        w1, w2 = printed_constraints(r[0], r[1], p['L'], p['R'])[0]
        W = np.cross(w1, w2)
        D = W @ ev(rm.I, r, p) @ W / (2 * p['m'] * p['R'])
        worst = max(worst, tools.rel_error(p['R'] ** 2 * D, printed_Da(r[0], r[1], p['L'],
                                                                       p['R'])))
    assert worst < tools.REL_TOL


def test_scaled_momentum_equation(reduced, evaluator, tools) -> None:
    """
    (7.25) with erratum 16: Sigma = c * 2mR/D_a^(3/2) Sigma_bar with one constant c.

    Erratum 16: the last term of Sigma_bar_11 is -2 sin a1 (2LR sin^3 a2 - R^2 sin 2a2); with
    the printed '+' the ratio is not constant.  Also h = sin(a1 - a2)/sqrt(D) (erratum 16's
    consistent integrating factor) is f up to a constant.
    """
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(7425)
    for _ in range(2):
        p = _params(rng)
        ratios, literal, f_ratios = [], [], []
        for r in tools.random_shapes(rng, 2, keep=_regular):
            S = ev(rm.Sigma, r, p)
            ratios.append((S / printed_Sigma(r[0], r[1], p['m'], p['L'], p['R'])).ravel())
            literal.append(S[0, 0] / printed_Sigma(r[0], r[1], p['m'], p['L'], p['R'],
                                                   corrected=False)[0, 0])
            D = printed_Da(r[0], r[1], p['L'], p['R']) / p['R'] ** 2
            f_ratios.append(float(ev(rm.f, r, p)) / (sin(r[0] - r[1]) / np.sqrt(D)))
        ratios = np.ravel(ratios)
        np.testing.assert_allclose(ratios, ratios[0], rtol=1e-9)
        np.testing.assert_allclose(f_ratios, f_ratios[0], rtol=1e-9)
        assert np.ptp(literal) > 1e-3 * abs(np.mean(literal))


def test_front_back_symmetry(compiled, tools) -> None:
    """Erratum 16: Sigma_11(a1, a2) = -Sigma_22(a2, a1) (derived, defaults)."""
    model = compiled(SYSTEM)
    rng = np.random.default_rng(7426)
    r = tools.random_shapes(rng, 2, keep=_regular).T
    S = model.Sigma(r)[0]
    S_swapped = model.Sigma(r[::-1])[0]
    assert tools.rel_error(S[0, 0], -S_swapped[1, 1]) < tools.REL_TOL


def test_compiled_connection_at_defaults(compiled, tools) -> None:
    """Table 7.11's A through load_model at L = R = 1 (errata 14-15)."""
    model = compiled(SYSTEM)
    rng = np.random.default_rng(7427)
    r = tools.random_shapes(rng, 2, keep=_regular).T
    assert tools.rel_error(model.A(r), printed_A(r[0], r[1], 1.0, 1.0)) < tools.REL_TOL


def test_height_and_gamma_parities(compiled) -> None:
    """
    Erratum 17: F2 = G2 = 0 on a1 = -a2 and F3 = G3 = 0 on a1 = a2 (the text swaps them).

    The printed parities hold: F1, G1 even about both lines; F2, G2 even about a1 = a2 and odd
    about a1 = -a2; F3, G3 even about a1 = -a2 and odd about a1 = a2.
    """
    model = compiled(SYSTEM)
    rng = np.random.default_rng(7428)
    r = rng.uniform(-1.2, 1.2, (2, 50))
    r = r[:, np.abs(np.sin(r[0] - r[1])) > 0.1]
    swap, anti = r[::-1], -r[::-1]
    for fn in (model.height, model.gamma):
        F, Fs, Fa = fn(r), fn(swap), fn(anti)
        np.testing.assert_allclose(Fs, np.array([1, 1, -1])[:, None] * F, rtol=1e-9,
                                   atol=1e-12)
        np.testing.assert_allclose(Fa, np.array([1, -1, 1])[:, None] * F, rtol=1e-9,
                                   atol=1e-12)
    t = np.array([0.3, -0.7, 1.1])
    assert np.all(np.abs(model.height(np.stack([t, -t]))[1]) < 1e-12)
    assert np.all(np.abs(model.gamma(np.stack([t, -t]))[1]) < 1e-12)
    assert np.all(np.abs(model.height(np.stack([t, t]))[2]) < 1e-12)
    assert np.all(np.abs(model.gamma(np.stack([t, t]))[2]) < 1e-12)


def test_singular_shapes(compiled) -> None:
    """
    Erratum 18: (+-pi/2, -+pi/2) is singular, and (pi, pi) for L = R.

    Elsewhere (a, a) is only a normalisation singularity (rho, Gamma_bar, Sigma regular).
    """
    model = compiled(SYSTEM)
    sing = np.array([[np.pi / 2, -np.pi / 2, np.pi], [-np.pi / 2, np.pi / 2, np.pi]])
    assert np.all(model.is_singular(sing))
    diag = np.array([[0.0, 0.5, -1.3, 2.0], [0.0, 0.5, -1.3, 2.0]])
    assert not np.any(model.is_singular(diag))
    assert np.all(np.isfinite(model.Gamma_bar(diag)))
    assert np.all(np.isfinite(model.Sigma(diag)))


def test_singular_point_for_short_outer_links(compiled) -> None:
    """Erratum 18: for R <= L, (a, a) with cos a = -R/L is singular (w1 parallel to w2)."""
    model = compiled(SYSTEM, {'L': 2.0, 'R': 1.0, 'j': 1.0})
    a = np.arccos(-0.5)
    assert np.all(model.is_singular(np.array([[a, -a], [a, -a]])))
    assert not np.any(model.is_singular(np.array([[a - 0.3, 0.4], [a - 0.3, 0.4]])))


def test_ch8_robot(compiled, tools) -> None:
    """
    Erratum 22: the Ch. 8 robot has R = 2L and a middle link with mass.

    It is still singular at (+-pi/2, -+pi/2), not on the diagonal, and its middle link
    changes A.
    """
    robot = compiled(SYSTEM, parameter_set='ch8_robot')
    assert robot.parameters['R'] == 2 * robot.parameters['L']
    assert robot.parameters['m_c'] > 0 and robot.parameters['j_c'] > 0
    assert np.all(robot.is_singular(np.array([[np.pi / 2, -np.pi / 2],
                                              [-np.pi / 2, np.pi / 2]])))
    g = np.linspace(-np.pi, np.pi, 37)
    assert not np.any(robot.is_singular(np.stack([g, g])))
    rng = np.random.default_rng(7429)
    r = tools.random_shapes(rng, 2, keep=_regular).T
    A = robot.A(r)
    massless = printed_A(r[0], r[1], robot.parameters['L'], robot.parameters['R'])
    assert tools.rel_error(A, massless) > 1e-3


def test_purely_kinematic_lines(compiled) -> None:
    """
    Section 7.4.2: l1 = {a2 = a1 + k pi} and l2 = {a2 = -a1 + 2k pi} keep rho_dot = 0.

    Both are integral curves of rho_dot = 0 (erratum 24: a1 = a2 is a purely kinematic
    line).  For the Ch. 8 robot (massive middle link) a2 = a1 and a2 = -a1 still are, by the
    front/back symmetry, but a2 = a1 + pi is not.
    """
    t = np.linspace(-1.3, 1.3, 9)
    one = np.ones_like(t)
    thesis, robot = compiled(SYSTEM), compiled(SYSTEM, parameter_set='ch8_robot')
    lines = [(np.stack([t, t]), np.stack([one, one])),
             (np.stack([t, -t]), np.stack([one, -one])),
             (np.stack([t, t + np.pi]), np.stack([one, one]))]
    for model, count in ((thesis, 3), (robot, 2)):
        for r, r_dot in lines[:count]:
            assert np.max(np.abs(model.rho_dot(r, r_dot))) < 1e-12
        off = model.rho_dot(np.stack([t, t + 0.5]), np.stack([one, one]))
        assert np.max(np.abs(off)) > 1e-3
    assert np.max(np.abs(robot.rho_dot(*lines[2]))) > 1e-3
