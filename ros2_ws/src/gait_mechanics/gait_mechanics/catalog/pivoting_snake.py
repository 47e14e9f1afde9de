"""
Pivoting three-link snake, the Lego robot (dissertation Section 7.1.3, Figs. 7.9-7.12).

The planar version of the pivoting dynamic model: the middle link (half length L) turns about
a fixed bearing at its centre, the fiber is SO(2) (the middle link's angle theta), and two
outer links of length R hang off its ends.  Four unit point masses: one at each end of the
middle link and one at each outer-link tip.  Nothing rolls; the system is purely mechanical.

The dissertation never defines the joint angles.  Following errata.md ("Conventions",
"Pivoting three-link snake"), both are counter-clockwise from the body x axis (the middle
link), and the tips are at ``+L e(0) + R e(alpha1)`` and ``-L e(0) + R e(alpha2)`` with
``e(a) = (cos a, sin a)``; the straight configuration is ``(alpha1, alpha2) = (0, pi)``.  With
these masses the derived height function (eq. 6.6) is the printed integrand of Section 7.1.3
including its factor ``L R^2 / 2``; the printed ``Delta theta = +(L R^2/2) iint ...`` has the
sign of erratum 1 (it holds for clockwise loops).

Joint limits: each outer link is driven by a hobby servo with about 200 degrees of travel,
mounted so that the travel covers the half plane y >= 0 of both joints (the links lie on
top of one another and may overlap in plan view).  This contains the square
``[0, pi]^2`` that the gait of Table 7.5 (erratum 8) fills, with 10 degrees to spare at each
end.
"""

from __future__ import annotations

import math

import sympy as sp

from gait_mechanics.description import Body, Parameter, SystemDescription, symbol

__all__ = ['DESCRIPTION']

a1, a2 = symbol('alpha1'), symbol('alpha2')
m, L, R = symbol('m'), symbol('L'), symbol('R')

_LOW, _HIGH = -math.pi / 18, math.pi + math.pi / 18

DESCRIPTION = SystemDescription(
    id='pivoting_snake',
    title='Pivoting three-link snake',
    section='7.1.3',
    group='SO(2)',
    base=(a1, a2),
    parameters=(
        Parameter('m', 1.0, 'kg', 'each of the four point masses'),
        Parameter('L', 1.0, 'm', 'half length of the middle link'),
        Parameter('R', 1.0, 'm', 'length of each outer link'),
    ),
    bodies=(
        Body('middle_front_end', m, 0, (L, 0), sp.Integer(0)),
        Body('middle_rear_end', m, 0, (-L, 0), sp.Integer(0)),
        Body('front_tip', m, 0, (L + R * sp.cos(a1), R * sp.sin(a1)), a1),
        Body('rear_tip', m, 0, (-L + R * sp.cos(a2), R * sp.sin(a2)), a2),
    ),
    joint_limits=((_LOW, _HIGH), (_LOW, _HIGH)),
    notes='Both joint angles counter-clockwise from the middle link, straight at (0, pi) '
          '(errata.md); printed Delta theta has the sign of erratum 1.',
)
