"""
Printed closed forms of the floating four-link snake (Section 9.1) vs the derived ones.

Reference forms are typed from the dissertation; the base variables and the relation
``F^3_jk = 8 F_3^{jk} / D^2`` are those of errata.md ("Four-link snake").
"""

from __future__ import annotations

import numpy as np
from numpy import cos, sin

SYSTEM = 'four_link_snake'


def printed_D(a1, a2, a3):
    """Return the printed D of Section 9.1."""
    return (22 + 5 * cos(a1) + 3 * cos(a1 - a2) + 9 * cos(a2) + cos(a1 - a2 - a3)
            + 5 * cos(a3) + 3 * cos(a2 + a3))


def printed_F3(a1, a2, a3) -> np.ndarray:
    """Return the printed F_3^{12}, F_3^{13}, F_3^{23} of Section 9.1."""
    F12 = 5 * sin(a1) - 3 * sin(a2) + sin(a1 - a3) + sin(a1 + a3) - sin(a2 + a3)
    F13 = 2 * sin(a1) + sin(a1 - a2) + sin(a1 - a3) - 2 * sin(a3) - sin(a2 + a3)
    F23 = -(cos(a2) * sin(a1)) + (3 + cos(a1)) * sin(a2) + (5 + 2 * cos(a1)) * sin(a3)
    return np.array([F12, F13, F23])


def test_classification(reduced) -> None:
    """Section 9.1: purely mechanical with a three-dimensional base."""
    rm = reduced(SYSTEM)
    assert (rm.system_type, rm.l, rm.m, rm.k) == ('purely_mechanical', 3, 3, 0)


def test_denominator(reduced, evaluator, tools) -> None:
    """Errata.md: the printed D equals 2 I_33 / (m l^2) for any m, l."""
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(9110)
    worst = 0.0
    for r in tools.random_shapes(rng, 3):
        m, ell = rng.uniform(0.5, 2.0, 2)
        I_lock = ev(rm.I, r, {'m': m, 'l': ell})
        worst = max(worst, tools.rel_error(2 * I_lock[2, 2] / (m * ell**2), printed_D(*r)))
    assert worst < tools.REL_TOL


def test_centre_of_mass_fixed(compiled, tools) -> None:
    """Section 9.1: the body frame is at the COM, so the first two rows of A vanish."""
    model = compiled(SYSTEM)
    rng = np.random.default_rng(9111)
    A = model.A(tools.random_shapes(rng, 3).T)
    assert A.shape == (3, 3, tools.N_SHAPES)
    assert np.max(np.abs(A[:2])) < 1e-14
    assert np.max(np.abs(A[2])) > 0.1


def test_height_functions(compiled, reduced, evaluator, tools) -> None:
    """
    The eq.-6.6 height functions of the pairs (1,2), (1,3), (2,3) are 8 F_3^{ij} / D^2.

    Erratum 1 concerns only the sign of the printed Delta theta = +8(...) (clockwise loops);
    the integrands themselves are compared here, at defaults (load_model) and for random
    m, l (symbolic).
    """
    model = compiled(SYSTEM)
    rng = np.random.default_rng(9112)
    r = tools.random_shapes(rng, 3).T
    F = model.height(r)
    assert F.shape == (3, 3, tools.N_SHAPES)
    assert tools.rel_error(F[2], 8 * printed_F3(*r) / printed_D(*r) ** 2) < tools.REL_TOL
    assert np.max(np.abs(F[:2])) < 1e-13
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    worst = 0.0
    for x in tools.random_shapes(rng, 3, count=10):
        m, ell = rng.uniform(0.5, 2.0, 2)
        H = ev(rm.height, x, {'m': m, 'l': ell})
        worst = max(worst, tools.rel_error(H[2], 8 * printed_F3(*x) / printed_D(*x) ** 2))
    assert worst < tools.REL_TOL


def test_no_singular_shapes(compiled) -> None:
    """Purely mechanical: the locked inertia never degenerates (D = 2 I_33/(m l^2) > 0)."""
    model = compiled(SYSTEM)
    g = np.linspace(-np.pi, np.pi, 13)
    r = np.stack(np.meshgrid(g, g, g))
    assert not np.any(model.is_singular(r))
