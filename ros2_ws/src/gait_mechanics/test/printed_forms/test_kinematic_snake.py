"""
Printed closed forms of the three-link kinematic snake (Section 7.2.1) vs the derived ones.

Erratum 9: eq. 7.3, the printed A, D, F1, F3 and the sets l1, l3 hold for a CLOCKWISE front
joint angle (front link at theta - sigma2); the catalog uses the standard counter-clockwise
convention.  The printed forms are therefore checked against a variant description built
here in the printed convention, and the standard forms of erratum 9 against the catalog.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy import cos, sin

SYSTEM = 'kinematic_snake'


# -- printed convention (eq. 7.3 and the printed A, F) -------------------------------------
def printed_constraints(s1: float, s2: float, L: float, R: float) -> tuple[np.ndarray, ...]:
    """Return (omega_xi, omega_r) of eq. 7.3 (rows: rear, middle, front wheel)."""
    wx = np.array([[-sin(s1), cos(s1), -R - L * cos(s1)], [0.0, 1.0, 0.0],
                   [sin(s2), cos(s2), R + L * cos(s2)]])
    wr = np.array([[-R, 0.0], [0.0, 0.0], [0.0, -R]])
    return wx, wr


def printed_A(a1: np.ndarray, a2: np.ndarray, L: float, R: float) -> np.ndarray:
    """Return the printed kinematic connection, D = R sin a1 + L sin(a1 - a2) - R sin a2."""
    D = R * sin(a1) + L * sin(a1 - a2) - R * sin(a2)
    z = 0 * a1
    return (R / D) * np.array([[R + L * cos(a2), R + L * cos(a1)], [z, z],
                               [-sin(a2), -sin(a1)]])


def printed_F(s1: np.ndarray, s2: np.ndarray, L: float, R: float) -> np.ndarray:
    """Return the printed (F1, F2, F3) of Section 7.2.1."""
    den = L * cos((s1 - s2) / 2) + R * cos((s1 + s2) / 2)
    F1 = (2 * L * R + (L**2 + R**2) * cos(s2) + cos(s1) * (L**2 + R**2 + 2 * L * R * cos(s2))) \
        / (-(4 / R) * den**2 * sin((s1 - s2) / 2)**2)
    F3 = R * sin((s1 + s2) / 2) / (2 * den * sin((s1 - s2) / 2)**2)
    return np.array([F1, 0 * s1, F3])


# -- standard convention (erratum 9) --------------------------------------------------------
def standard_A(s1: np.ndarray, s2: np.ndarray, L: float, R: float) -> np.ndarray:
    """Return erratum 9's A_std, D = R(sin s1 + sin s2) + L sin(s1 + s2)."""
    D = R * (sin(s1) + sin(s2)) + L * sin(s1 + s2)
    z = 0 * s1
    return (R / D) * np.array([[R + L * cos(s2), -(R + L * cos(s1))], [z, z],
                               [sin(s2), sin(s1)]])


def standard_F(s1: np.ndarray, s2: np.ndarray, L: float, R: float) -> np.ndarray:
    """Return erratum 9's F1, F2 = 0, F3 in the standard convention."""
    den = L * cos((s1 + s2) / 2) + R * cos((s1 - s2) / 2)
    F1 = R * (2 * L * R + (L**2 + R**2) * cos(s2)
              + cos(s1) * (L**2 + R**2 + 2 * L * R * cos(s2))) / (
        4 * den**2 * sin((s1 + s2) / 2)**2)
    F3 = -R * sin((s1 - s2) / 2) / (2 * den * sin((s1 + s2) / 2)**2)
    return np.array([F1, 0 * s1, F3])


@functools.lru_cache(maxsize=1)
def _printed_convention_model():
    """Reduce the kinematic snake with the front joint angle measured clockwise."""
    import sympy as sp

    from gait_mechanics.catalog import get_description
    from gait_mechanics.description import SystemDescription, Wheel
    from gait_mechanics.reduction import reduce

    desc = get_description(SYSTEM)
    s1, s2 = desc.base
    L, R = (p.symbol for p in desc.parameters if p.name in ('L', 'R'))
    rear = (-L - R * sp.cos(s1), -R * sp.sin(s1))
    front = (L + R * sp.cos(s2), -R * sp.sin(s2))
    variant = SystemDescription(
        id='kinematic_snake_printed_convention', title=desc.title, section=desc.section,
        group=desc.group, base=desc.base, parameters=desc.parameters, bodies=desc.bodies,
        wheels=(Wheel('rear', rear, s1), Wheel('middle', (0, 0), sp.Integer(0)),
                Wheel('front', front, -s2)))
    return reduce(variant)


def _params(rng: np.random.Generator) -> dict[str, float]:
    L, R = rng.uniform(0.3, 2.0, 2)
    return {'L': float(L), 'R': float(R), 'm': 1.0}


def test_classification(reduced) -> None:
    """Section 7.2.1: three independent constraints on SE(2): principally kinematic."""
    rm = reduced(SYSTEM)
    assert (rm.system_type, rm.l, rm.m, rm.k) == ('principally_kinematic', 3, 2, 3)


def test_constraints_eq_7_3(evaluator, tools) -> None:
    """Eq. 7.3 (printed convention, erratum 9): each wheel row is parallel to the derived one."""
    rm = _printed_convention_model()
    ev = evaluator(rm)
    rng = np.random.default_rng(7210)
    worst = 0.0
    for r in tools.random_shapes(rng, 2):
        p = _params(rng)
        derived = np.hstack([ev(rm.omega_xi, r, p), ev(rm.omega_r, r, p)])
        printed = np.hstack(printed_constraints(r[0], r[1], p['L'], p['R']))
        for i in range(3):
            worst = max(worst, tools.parallel_error(derived[i], printed[i]))
    assert worst < tools.REL_TOL


def test_printed_connection_and_heights(evaluator, tools) -> None:
    """Erratum 9: printed A, D, F1, F2 = 0, F3 hold for the clockwise front angle."""
    rm = _printed_convention_model()
    ev = evaluator(rm)
    rng = np.random.default_rng(7211)
    worst_A = worst_F = 0.0
    for r in tools.random_shapes(rng, 2):
        p = _params(rng)
        D = p['R'] * sin(r[0]) + p['L'] * sin(r[0] - r[1]) - p['R'] * sin(r[1])
        if abs(D) < 0.2:
            continue
        worst_A = max(worst_A, tools.rel_error(ev(rm.A, r, p),
                                               printed_A(r[0], r[1], p['L'], p['R'])))
        worst_F = max(worst_F, tools.rel_error(ev(rm.height, r, p)[:, 0],
                                               printed_F(r[0], r[1], p['L'], p['R'])))
    assert worst_A < tools.REL_TOL
    assert worst_F < tools.REL_TOL


def test_standard_connection_and_heights(reduced, evaluator, tools) -> None:
    """Erratum 9: the catalog (counter-clockwise angles) has A_std, F_std of the erratum."""
    rm = reduced(SYSTEM)
    ev = evaluator(rm)
    rng = np.random.default_rng(7212)
    worst_A = worst_F = 0.0
    for r in tools.random_shapes(rng, 2):
        p = _params(rng)
        D = p['R'] * (sin(r[0]) + sin(r[1])) + p['L'] * sin(r[0] + r[1])
        if abs(D) < 0.2:
            continue
        worst_A = max(worst_A, tools.rel_error(ev(rm.A, r, p),
                                               standard_A(r[0], r[1], p['L'], p['R'])))
        worst_F = max(worst_F, tools.rel_error(ev(rm.height, r, p)[:, 0],
                                               standard_F(r[0], r[1], p['L'], p['R'])))
    assert worst_A < tools.REL_TOL
    assert worst_F < tools.REL_TOL


def test_convention_map(compiled, tools) -> None:
    """Erratum 9: A_std(s1, s2) = A_printed(s1, -s2) diag(1, -1), F_std = -F_printed(s1, -s2)."""
    model = compiled(SYSTEM)
    rng = np.random.default_rng(7213)
    r = tools.random_shapes(
        rng, 2, keep=lambda x: abs(sin(x[0]) + sin(x[1]) + sin(x[0] + x[1])) > 0.2).T
    A = model.A(r)
    A_mapped = printed_A(r[0], -r[1], 1.0, 1.0) * np.array([1.0, -1.0])[None, :, None]
    assert tools.rel_error(A, A_mapped) < tools.REL_TOL
    assert tools.rel_error(model.height(r), -printed_F(r[0], -r[1], 1.0, 1.0)) < tools.REL_TOL


def test_singular_sets(compiled) -> None:
    """
    Check the singular set of erratum 9 in the standard convention.

    It is a2 = -a1, and for L = R also a1 = pi and a2 = pi (the unbounded set l3 of F3,
    mapped); the shapes are regular elsewhere.
    """
    model = compiled(SYSTEM)
    t = np.linspace(-2.5, 2.5, 11)
    assert np.all(model.is_singular(np.stack([t, -t])))
    assert np.all(model.is_singular(np.stack([np.full_like(t, np.pi), t])))
    assert np.all(model.is_singular(np.stack([t, np.full_like(t, np.pi)])))
    assert np.all(np.abs(model.singular_value(np.stack([t, -t]))) < 1e-9)
    regular = np.array([[0.5, 1.0, 2.0, -0.3], [0.7, 0.2, 0.6, 1.4]])
    assert not np.any(model.is_singular(regular))
    assert np.all(np.abs(model.singular_value(regular)) > 1e-3)


def test_printed_convention_singular_line(evaluator) -> None:
    """
    Erratum 9: in the printed convention the singular line is sigma1 = sigma2 (l1).

    For L = R the unbounded set l3 of F3 adds a1 = pi and a2 = pi.
    """
    rm = _printed_convention_model()
    ev = evaluator(rm)
    p = {'L': 1.3, 'R': 0.8, 'm': 1.0}
    for s in (-2.0, -0.4, 0.9, 2.2):
        assert abs(np.linalg.det(ev(rm.singular_matrix, (s, s), p))) < 1e-12
        assert abs(np.linalg.det(ev(rm.singular_matrix, (s, -s), p))) > 1e-3
        assert abs(np.linalg.det(ev(rm.singular_matrix, (np.pi, s), p))) > 1e-3
    equal = {'L': 1.0, 'R': 1.0, 'm': 1.0}
    for s in (-2.0, -0.4, 0.9, 2.2):
        assert abs(np.linalg.det(ev(rm.singular_matrix, (np.pi, s), equal))) < 1e-12
        assert abs(np.linalg.det(ev(rm.singular_matrix, (s, np.pi), equal))) < 1e-12


def test_height_function_claims(compiled) -> None:
    """
    Check the height-function claims of erratum 9 (standard convention).

    F1 > 0 everywhere, even about every line a2 = a1 + k; F3 odd about a2 = a1 (its zero
    line) and even about a2 = -a1.
    """
    model = compiled(SYSTEM)
    g = np.linspace(-3.0, 3.0, 61)
    r = np.stack(np.meshgrid(g, g))
    ok = (np.abs(np.sin((r[0] + r[1]) / 2)) > 0.05) \
        & (np.abs(np.cos(r[0] / 2) * np.cos(r[1] / 2)) > 0.05)
    F = model.height(r, on_singular='nan')
    assert not np.any(np.isnan(F[0][ok]))
    assert np.all(F[0][ok] > 0)
    rng = np.random.default_rng(7214)
    pts = rng.uniform(-2.5, 2.5, (2, 200))

    def regular(x):
        return (np.abs(np.sin((x[0] + x[1]) / 2)) > 0.1) \
            & (np.abs(np.cos(x[0] / 2) * np.cos(x[1] / 2)) > 0.1)

    pts = pts[:, regular(pts)][:, :50]
    F0 = model.height(pts)
    for k in (0.0, 0.7, -1.1):
        mirrored = np.stack([pts[1] - k, pts[0] + k])
        sel = regular(mirrored)
        np.testing.assert_allclose(model.height(mirrored[:, sel])[0], F0[0][sel], rtol=1e-10)
    np.testing.assert_allclose(model.height(pts[::-1])[2], -F0[2], rtol=1e-10)
    np.testing.assert_allclose(model.height(-pts[::-1])[2], F0[2], rtol=1e-10)
    diag = np.array([[0.3, 1.2, -0.8], [0.3, 1.2, -0.8]])
    assert np.all(np.abs(model.height(diag)[2]) < 1e-12)


def test_middle_row_vanishes(compiled) -> None:
    """F2 = 0 and A^2 = 0: the middle wheel never slides along its axle (Section 7.2.1)."""
    model = compiled(SYSTEM)
    r = np.array([[0.4, 1.9], [1.1, -0.6]])
    assert np.all(np.abs(model.A(r)[1]) < 1e-14)
    assert np.all(np.abs(model.height(r)[1]) < 1e-12)
