"""
Printed closed forms of the pivoting three-link snake (Section 7.1.3) vs the derived ones.

The reference height function is the integrand of the printed Delta theta formula, typed
from the dissertation; the joint-angle convention and masses are those of errata.md.
"""

from __future__ import annotations

import numpy as np
from numpy import cos, sin

SYSTEM = 'pivoting_snake'


def printed_height(a1: np.ndarray, a2: np.ndarray, L: float, R: float) -> np.ndarray:
    """Return ``(L R^2/2) (R(sin a1 + sin a2) - L sin(a1 - a2)) / (2L^2 + R^2 + ...)^2``."""
    return (L * R**2 / 2) * (R * (sin(a1) + sin(a2)) - L * sin(a1 - a2)) / (
        2 * L**2 + R**2 + L * R * (cos(a1) - cos(a2)))**2


def test_classification(reduced) -> None:
    """Section 7.1.3: purely mechanical, fiber SO(2), two joint angles."""
    rm = reduced(SYSTEM)
    assert (rm.system_type, rm.l, rm.m, rm.k) == ('purely_mechanical', 1, 2, 0)


def test_height_function_symbolic(reduced) -> None:
    """The derived eq.-6.6 height function simplifies to the printed integrand (any L, R, m)."""
    import sympy as sp

    rm = reduced(SYSTEM)
    a1, a2 = rm.base
    names = {p.name: p for p in rm.parameters}
    L, R = names['L'], names['R']
    printed = (L * R**2 / 2) * (R * (sp.sin(a1) + sp.sin(a2)) - L * sp.sin(a1 - a2)) / (
        2 * L**2 + R**2 + L * R * (sp.cos(a1) - sp.cos(a2)))**2
    assert sp.simplify(rm.height[0, 0] - printed) == 0


def test_height_function_compiled(compiled, tools) -> None:
    """The compiled height function (defaults) equals the printed integrand at 50 shapes."""
    model = compiled(SYSTEM)
    rng = np.random.default_rng(7130)
    r = tools.random_shapes(rng, 2).T
    F = model.height(r)
    assert F.shape == (1, tools.N_SHAPES)
    assert tools.rel_error(F[0], printed_height(r[0], r[1], 1.0, 1.0)) < tools.REL_TOL


def test_delta_theta_sign(compiled) -> None:
    """
    Erratum 1: for a counter-clockwise loop Delta theta = -iint F, not the printed +iint F.

    SO(2) is commutative, so Delta theta = closed-int(-A dr) exactly; the loop is a circle of
    radius 0.4 about (pi/2, pi/2) inside the positive region of F.
    """
    model = compiled(SYSTEM)
    centre, rad = np.array([np.pi / 2, np.pi / 2]), 0.4
    t = np.linspace(0.0, 2 * np.pi, 2048, endpoint=False)
    r = centre[:, None] + rad * np.stack([np.cos(t), np.sin(t)])
    rdot = rad * np.stack([-np.sin(t), np.cos(t)])
    A = model.A(r)[0]
    delta_theta = -np.sum(A * rdot, axis=0).mean() * 2 * np.pi
    # iint over the disc of the printed integrand (Gauss-Legendre in radius, uniform angle).
    x, w = np.polynomial.legendre.leggauss(40)
    rho = (x + 1) * rad / 2
    phi = np.linspace(0.0, 2 * np.pi, 256, endpoint=False)
    rr, pp = np.meshgrid(rho, phi, indexing='ij')
    F = printed_height(centre[0] + rr * np.cos(pp), centre[1] + rr * np.sin(pp), 1.0, 1.0)
    area_integral = np.sum(w[:, None] * rr * F) * (rad / 2) * (2 * np.pi / len(phi))
    assert area_integral > 0.01
    assert abs(delta_theta + area_integral) < 1e-9 * abs(area_integral)


def test_straight_configuration(reduced) -> None:
    """Errata.md: the straight snake is (alpha1, alpha2) = (0, pi): all masses on the x axis."""
    rm = reduced(SYSTEM)
    a1, a2 = rm.base
    subs = {a1: 0, a2: np.pi}
    for body in rm.description.bodies:
        assert abs(float(body.position[1].subs(subs).subs(
            dict.fromkeys(rm.parameters, 1.0)))) < 1e-12


def test_no_singular_shapes(compiled) -> None:
    """Purely mechanical: I = 2(2L^2 + R^2 + LR(cos a1 - cos a2)) never vanishes."""
    model = compiled(SYSTEM)
    r = np.stack(np.meshgrid(np.linspace(-np.pi, np.pi, 41), np.linspace(-np.pi, np.pi, 41)))
    assert not np.any(model.is_singular(r))


def test_gait_region_is_non_negative(compiled) -> None:
    """Section 7.1.3 (erratum 8): the square [0, pi]^2 of Table 7.5's gait has F >= 0."""
    model = compiled(SYSTEM)
    g = np.linspace(0.0, np.pi, 31)
    F = model.height(np.stack(np.meshgrid(g, g)))[0]
    assert np.min(F) > -1e-14
    assert np.max(F) > 0.05
