"""
Floating three-link snake (dissertation Section 7.1.1, Fig. 7.1, Table 7.1).

Three links of length 2l, mass m at each link centre and inertia j = m l^2 about it, floating
in the plane; no wheels, so the system is purely mechanical (started at rest).  The body
frame is at the centre of mass of the whole snake with its x axis along the middle link;
the base variables are the joint angles (alpha1, alpha2) of the rear and front links relative
to the middle link, both counter-clockwise.

Conventions (errata.md, "Floating snakes" and errata 3-4): Table 7.1's orientation column is
garbled; it reads middle link theta, rear link theta + alpha1, front link theta + alpha2.  The
table writes L for the half link length the text calls l.  The link centres are (Table 7.1,
relative to the COM frame at g = e)

- rear:   ``-l (1, 0) - (2/3) l e(alpha1) - (1/3) l e(alpha2)``
- middle: ``(1/3) l (e(alpha1) - e(alpha2))``
- front:  ``+l (1, 0) + (1/3) l e(alpha1) + (2/3) l e(alpha2)``

with ``e(a) = (cos a, sin a)``.  The derived I, IA, m, A and F3 reproduce the printed ones
(F3 with erratum 2: the definition line swaps the derivative order, the final expression is
eq. 6.6).
"""

from __future__ import annotations

import math

import sympy as sp

from gait_mechanics.description import Body, Parameter, SystemDescription, symbol

__all__ = ['DESCRIPTION']

a1, a2 = symbol('alpha1'), symbol('alpha2')
m, ell = symbol('m'), symbol('l')


def _e(angle: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    return (sp.cos(angle), sp.sin(angle))


_e1, _e2 = _e(a1), _e(a2)
_j = m * ell ** 2

DESCRIPTION = SystemDescription(
    id='floating_snake',
    title='Floating three-link snake',
    section='7.1.1',
    group='SE(2)',
    base=(a1, a2),
    parameters=(
        Parameter('m', 1.0, 'kg', 'mass of each link, at its centre'),
        Parameter('l', 1.0, 'm', 'half length of each link (links are 2l long)'),
    ),
    bodies=(
        Body('rear', m, _j,
             (-ell - sp.Rational(2, 3) * ell * _e1[0] - sp.Rational(1, 3) * ell * _e2[0],
              -sp.Rational(2, 3) * ell * _e1[1] - sp.Rational(1, 3) * ell * _e2[1]),
             a1),
        Body('middle', m, _j,
             (sp.Rational(1, 3) * ell * (_e1[0] - _e2[0]),
              sp.Rational(1, 3) * ell * (_e1[1] - _e2[1])),
             sp.Integer(0)),
        Body('front', m, _j,
             (ell + sp.Rational(1, 3) * ell * _e1[0] + sp.Rational(2, 3) * ell * _e2[0],
              sp.Rational(1, 3) * ell * _e1[1] + sp.Rational(2, 3) * ell * _e2[1]),
             a2),
    ),
    joint_limits=((-math.pi, math.pi), (-math.pi, math.pi)),
    notes='Body frame at the COM, x along the middle link; Table 7.1 read with errata 3-4.',
)
