"""
Floating four-link snake (dissertation Section 9.1, Figs. 9.1-9.4).

The three-dimensional-base extension of the floating three-link snake: four links of length
2l, mass m at each link centre and inertia j = m l^2 about it, floating in the plane; purely
mechanical (started at rest).  The body frame is at the centre of mass of the whole snake
with x along link 2 (errata.md, "Floating snakes").

Base variables (errata.md, "Four-link snake"; the dissertation does not define them): alpha1
and alpha2 are the orientations of links 1 and 3 relative to link 2, and alpha3 is that of
link 4 relative to link 3, all counter-clockwise; the links are chained 1-2-3-4 with link 1
behind link 2, as the rear link of the three-link snake (Table 7.1).  With ``e(a) = (cos a,
sin a)`` and link 2's centre at c2, the link centres are

- link 1: ``c2 - l e(0) - l e(alpha1)``, orientation theta + alpha1;
- link 2: ``c2``, orientation theta;
- link 3: ``c2 + l e(0) + l e(alpha2)``, orientation theta + alpha2;
- link 4: ``c3 + l e(alpha2) + l e(alpha2 + alpha3)``, orientation theta + alpha2 + alpha3;

all shifted so that their mean (the centre of mass) is the origin.  This reproduces the
printed D = 2 I_33 / (m l^2) and the three F_3^{ij}: ``8 F_3^{ij} / D^2`` are the height
functions F^3_jk = dA^3_k/dr_j - dA^3_j/dr_k of the pairs (1,2), (1,3), (2,3).  The printed
Delta theta = +8(...) has the sign of erratum 1.  The gaits of Table 9.1 are lost (erratum 11).

Joint limits: adjacent links fold onto each other at +-pi; +-165 degrees.
"""

from __future__ import annotations

import math

import sympy as sp

from gait_mechanics.description import Body, Parameter, SystemDescription, symbol

__all__ = ['DESCRIPTION']

a1, a2, a3 = symbol('alpha1'), symbol('alpha2'), symbol('alpha3')
m, ell = symbol('m'), symbol('l')


def _e(angle: sp.Expr) -> sp.Matrix:
    """Return the unit vector at ``angle``."""
    return sp.Matrix([sp.cos(angle), sp.sin(angle)])


_c2 = sp.Matrix([0, 0])
_c1 = _c2 - ell * _e(0) - ell * _e(a1)
_c3 = _c2 + ell * _e(0) + ell * _e(a2)
_c4 = _c3 + ell * _e(a2) + ell * _e(a2 + a3)
_com = (_c1 + _c2 + _c3 + _c4) / 4
_j = m * ell ** 2
_LIMIT = 11 * math.pi / 12


def _link(name: str, centre: sp.Matrix, orientation: sp.Expr) -> Body:
    """Return a link of mass m and inertia m l^2 centred at ``centre`` (relative to the COM)."""
    rel = centre - _com
    return Body(name, m, _j, (sp.expand(rel[0]), sp.expand(rel[1])), orientation)


DESCRIPTION = SystemDescription(
    id='four_link_snake',
    title='Floating four-link snake',
    section='9.1',
    group='SE(2)',
    base=(a1, a2, a3),
    parameters=(
        Parameter('m', 1.0, 'kg', 'mass of each link, at its centre'),
        Parameter('l', 1.0, 'm', 'half length of each link (links are 2l long)'),
    ),
    bodies=(
        _link('link1', _c1, a1),
        _link('link2', _c2, sp.Integer(0)),
        _link('link3', _c3, a2),
        _link('link4', _c4, a2 + a3),
    ),
    joint_limits=((-_LIMIT, _LIMIT),) * 3,
    notes='Body frame at the COM, x along link 2; alpha1, alpha2 = links 1, 3 relative to '
          'link 2, alpha3 = link 4 relative to link 3 (errata.md).',
)
