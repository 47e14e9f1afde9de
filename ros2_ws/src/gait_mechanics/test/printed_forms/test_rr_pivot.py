"""
Printed closed forms of the pivoting dynamic model (Section 7.1.2, Table 7.3) vs the derived.

Reference functions are typed from the dissertation with the corrections of errata.md
(items 5 and 6 of "Mechanical systems"); nothing here comes from the code under test.
"""

from __future__ import annotations

import numpy as np
from numpy import cos, sin

SYSTEM = 'rr_pivot'


def printed_blocks(a1: float, a2: float, L: float, R: float) -> tuple[np.ndarray, ...]:
    """Return the printed I, IA, m of Section 7.1.2, I read as erratum 5 says."""
    c1, c2, s1, s2 = cos(a1), cos(a2), sin(a1), sin(a2)
    cc = cos(2 * a1) + cos(2 * a2)
    ss = sin(2 * a1) + sin(2 * a2)
    I_lock = np.array([
        [2 * (L**2 + 2 * R**2), 2 * L * R * (c2 - c1), 2 * L * R * (s2 - s1)],
        [2 * L * R * (c2 - c1), 2 * (5 * L**2 + R**2) - R**2 * cc, -R**2 * ss],
        [2 * L * R * (s2 - s1), -R**2 * ss, 2 * (4 * L**2 + R**2) + R**2 * cc],
    ])
    IA = np.array([
        [2 * R**2, 2 * R**2],
        [-2 * L * R * c1, 2 * L * R * c2],
        [-2 * L * R * s1, 2 * L * R * s2],
    ])
    m = np.array([[2 * R**2, 0.0], [0.0, 2 * R**2]])
    return I_lock, IA, m


def printed_f(a1: float, a2: float, L: float, R: float) -> tuple[float, ...]:
    """Return Table 7.3's f_1^1, f_1^2, f_2^1, f_2^2, f_3^1, f_3^2 (erratum 6 operators)."""
    L2, R2 = L**2, R**2
    f11 = (31 * L**4 + 15 * L2 * R2 + R**4 + L2 * (L2 + R2) * cos(2 * a1)
           + L2 * (9 * L2 + 4 * R2) * cos(a1 - a2)
           + R2 * (-((L2 + R2) * cos(2 * (a1 - a2))) + L2 * cos(2 * a2))
           - L**4 * cos(a1 + a2))
    f12 = (31 * L**4 + 15 * L2 * R2 + R**4 + L2 * R2 * cos(2 * a1)
           + L2 * (9 * L2 + 4 * R2) * cos(a1 - a2)
           + (L2 + R2) * (-(R2 * cos(2 * (a1 - a2))) + L2 * cos(2 * a2))
           - L**4 * cos(a1 + a2))
    f21 = (-((8 * L**4 + 10 * L2 * R2 + 3 * R**4) * cos(a1))
           - R2 * ((2 * L2 + R2) * cos(a1 - 2 * a2) + (L2 + R2) * cos(2 * a1 - a2)
                   + (7 * L2 + 3 * R2) * cos(a2)))
    f22 = (R2 * (7 * L2 + 3 * R2) * cos(a1) + R2 * (L2 + R2) * cos(a1 - 2 * a2)
           + (2 * L2 + R2) * (R2 * cos(2 * a1 - a2) + (4 * L2 + 3 * R2) * cos(a2)))
    f31 = (-(10 * L**4 + 12 * L2 * R2 + 3 * R**4) * sin(a1)
           - R2 * ((L2 + R2) * sin(2 * a1 - a2) - ((2 * L2 + R2) * sin(a1 - 2 * a2))
                   + 3 * (3 * L2 + R2) * sin(a2)))
    f32 = (R2 * (3 * (3 * L2 + R2) * sin(a1) - (L2 + R2) * sin(a1 - 2 * a2)
                 + (2 * L2 + R2) * sin(2 * a1 - a2))
           + (10 * L**4 + 12 * L2 * R2 + 3 * R**4) * sin(a2))
    return f11, f12, f21, f22, f31, f32


def printed_D_corrected(a1: float, a2: float, L: float, R: float) -> float:
    """Return the denominator D of Table 7.3 as corrected by erratum 6."""
    L2, R2 = L**2, R**2
    return ((40 * L**6 + 80 * L**4 * R2 + 31 * L2 * R**4 + 2 * R**6
             + 2 * L2 * R2 * (L2 + R2) * cos(2 * a1)) / R2
            + 2 * L2 * (9 * L2 + 4 * R2) * cos(a1 - a2)
            - R2 * (3 * L2 + 2 * R2) * cos(2 * (a1 - a2))
            + 2 * L2 * (L2 + R2) * cos(2 * a2) - 2 * L**4 * cos(a1 + a2))


def printed_D_literal(a1: float, a2: float, L: float, R: float) -> float:
    """Return D exactly as Table 7.3 prints it (4 L^6, no cos(a1 - a2) term)."""
    L2, R2 = L**2, R**2
    return ((4 * L**6 + 80 * L**4 * R2 + 31 * L2 * R**4 + 2 * R**6
             + 2 * L2 * R2 * (L2 + R2) * cos(2 * a1)) / R2
            - R2 * (3 * L2 + 2 * R2) * cos(2 * (a1 - a2))
            + 2 * L2 * (L2 + R2) * cos(2 * a2) - 2 * L**4 * cos(a1 + a2))


def printed_A(a1: float, a2: float, L: float, R: float) -> np.ndarray:
    """Return A = (1/D) [[f_1^1, f_1^2], [(L/R) f_2^j], [(L/R) f_3^j]] (erratum 6)."""
    f11, f12, f21, f22, f31, f32 = printed_f(a1, a2, L, R)
    k = L / R
    return np.array([[f11, f12], [k * f21, k * f22], [k * f31, k * f32]]) \
        / printed_D_corrected(a1, a2, L, R)


def _params(rng: np.random.Generator) -> dict[str, float]:
    L, R = rng.uniform(0.3, 2.0, 2)
    return {'m': 1.0, 'L': float(L), 'R': float(R)}


def test_classification(reduced) -> None:
    """Section 7.1.2: purely mechanical on SO(3) x S x S."""
    rm = reduced(SYSTEM)
    assert (rm.system_type, rm.l, rm.m, rm.k) == ('purely_mechanical', 3, 2, 0)


def test_mass_matrix_blocks(reduced, evaluator, tools) -> None:
    """
    Printed I, IA, m = twice the derived blocks of unit masses (erratum 5).

    Erratum 5: the fifth mass sits at (0, 0, L); the garbled I is read as
    ``2(5L^2+R^2) - R^2(cos 2a1 + cos 2a2)`` etc.; the printed blocks carry an overall 2.
    """
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(712)
    worst = 0.0
    for r in tools.random_shapes(rng, 2):
        p = _params(rng)
        expected = printed_blocks(r[0], r[1], p['L'], p['R'])
        for blk, exp in zip((rm.I, rm.IA, rm.m_matrix), expected, strict=True):
            worst = max(worst, tools.rel_error(2.0 * ev(blk, r, p), exp))
    assert worst < tools.REL_TOL


def test_connection_table_7_3(compiled, tools) -> None:
    """
    A = I^-1 IA equals Table 7.3 for any L, R (erratum 6: D, operators, L/R prefactors).

    Erratum 6: D corrected (40 L^6 and the cos(a1 - a2) term), a '-' before the second lines
    of f_2^1, f_3^1 and a '+' before those of f_1^2, f_2^2, f_3^2, and
    ``A = (1/D)[[f_1^j], [(L/R) f_2^j], [(L/R) f_3^j]]``.  Compiled evaluators at five random
    (L, R), ten shapes each.
    """
    rng = np.random.default_rng(713)
    worst = 0.0
    for _ in range(5):
        p = _params(rng)
        model = compiled(SYSTEM, p)
        r = tools.random_shapes(rng, 2, count=10)
        expected = np.stack([printed_A(a1, a2, p['L'], p['R']) for a1, a2 in r], axis=-1)
        worst = max(worst, tools.rel_error(model.A(r.T), expected))
    assert worst < tools.REL_TOL


def test_denominator_is_twice_det_I_over_R2(reduced, evaluator, tools) -> None:
    """Erratum 6: corrected D = 2 det(I)/R^2 for unit masses; the printed D is not."""
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(714)
    worst, literal = 0.0, 0.0
    for r in tools.random_shapes(rng, 2):
        p = _params(rng)
        derived = 2.0 * np.linalg.det(ev(rm.I, r, p)) / p['R'] ** 2
        worst = max(worst, tools.rel_error(derived, printed_D_corrected(r[0], r[1], p['L'],
                                                                        p['R'])))
        literal = max(literal, tools.rel_error(derived, printed_D_literal(r[0], r[1], p['L'],
                                                                          p['R'])))
    assert worst < tools.REL_TOL
    assert literal > 1e-2


def test_compiled_connection_at_defaults(compiled, tools) -> None:
    """The compiled A (load_model, defaults L = R = 1) equals Table 7.3 (erratum 6)."""
    model = compiled(SYSTEM)
    rng = np.random.default_rng(715)
    shapes = tools.random_shapes(rng, 2)
    A = model.A(shapes.T)
    expected = np.stack([printed_A(a1, a2, 1.0, 1.0) for a1, a2 in shapes], axis=-1)
    assert A.shape == (3, 2, tools.N_SHAPES)
    assert tools.rel_error(A, expected) < tools.REL_TOL


def test_height_function_symmetries(compiled, tools) -> None:
    """
    Fig. 7.7 claims (correct per erratum 5): F1 odd/even, F2 even/odd, F3 even/even.

    The first parity is about a2 = a1 ((a1, a2) -> (a2, a1)), the second about a2 = -a1
    ((a1, a2) -> (-a2, -a1)).
    """
    model = compiled(SYSTEM)
    rng = np.random.default_rng(716)
    r = tools.random_shapes(rng, 2).T
    F = model.height(r)
    F_swap = model.height(r[::-1])
    F_anti = model.height(-r[::-1])
    assert F.shape == (3, tools.N_SHAPES)
    expected_swap = np.array([-1.0, 1.0, 1.0])[:, None] * F
    expected_anti = np.array([1.0, -1.0, 1.0])[:, None] * F
    assert tools.rel_error(F_swap, expected_swap) < tools.REL_TOL
    assert tools.rel_error(F_anti, expected_anti) < tools.REL_TOL
    assert np.max(np.abs(F)) > 1e-3


def test_no_singular_shapes(compiled) -> None:
    """Section 7.1.2: no height function has unbounded regions (I is never singular)."""
    model = compiled(SYSTEM)
    grid = np.meshgrid(np.linspace(-np.pi, np.pi, 41), np.linspace(-np.pi, np.pi, 41))
    r = np.stack(grid)
    assert not np.any(model.is_singular(r))
    assert np.all(np.isfinite(model.height(r)))
