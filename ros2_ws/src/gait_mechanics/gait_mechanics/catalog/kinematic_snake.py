"""
Three-link kinematic snake (dissertation Section 7.2.1, Fig. 7.13, eq. 7.3, Table 7.6).

Three links joined by two revolute joints, each carrying a passive wheel set whose axle is
perpendicular to its link.  The middle link has half length L; each outer wheel sits a
distance R from its joint.  The body frame is at the middle wheel, x along the middle link
(so y is along the middle wheel's axle); three no-slip constraints span the SE(2) fiber, so
the system is principally kinematic (eq. 4.9) and masses do not affect its motion.

Angle convention: the dissertation mixes two (erratum 9).  This catalog uses the STANDARD
one, both joint angles counter-clockwise (the one of the prose, of the singular line
``alpha2 = -alpha1`` where all wheel axles meet, of the symmetry claims, of Section 7.2.2 and
of the gaits of Table 7.6):

- rear link orientation ``theta + alpha1``; rear wheel at ``(-L, 0) - R e(alpha1)``;
- front link orientation ``theta + alpha2``; front wheel at ``(L, 0) + R e(alpha2)``;
- middle wheel at the origin, rolling along x;

with ``e(a) = (cos a, sin a)``; straight is ``(0, 0)``.  Eq. 7.3, the printed connection, D,
F1, F3 and the sets l1, l3 hold in the other convention, front link at ``theta - sigma2``;
``A_std(s1, s2) = A_printed(s1, -s2) diag(1, -1)`` and ``F_std(s1, s2) = -F_printed(s1, -s2)``
(erratum 9).  In this convention F1 > 0 everywhere, and the singular set is
``sin((a1 + a2)/2) (L cos((a1 + a2)/2) + R cos((a1 - a2)/2)) = 0``: the line a2 = -a1, and for
L = R also a1 = pi and a2 = pi.

Masses (irrelevant to the motion, used only by full-dynamics simulations): a point mass m at
each wheel set.

Joint limits: mechanical only (a singular line is not a limit).  An outer link folds onto the
middle link at +-pi and its wheel set hits the middle one shortly before; +-165 degrees leaves
room for the gaits of Table 7.6, which reach 162 degrees.
"""

from __future__ import annotations

import math

import sympy as sp

from gait_mechanics.description import Body, Parameter, SystemDescription, symbol, Wheel

__all__ = ['DESCRIPTION']

a1, a2 = symbol('alpha1'), symbol('alpha2')
m, L, R = symbol('m'), symbol('L'), symbol('R')

_REAR = (-L - R * sp.cos(a1), -R * sp.sin(a1))
_FRONT = (L + R * sp.cos(a2), R * sp.sin(a2))
_LIMIT = 11 * math.pi / 12

DESCRIPTION = SystemDescription(
    id='kinematic_snake',
    title='Three-link kinematic snake',
    section='7.2.1',
    group='SE(2)',
    base=(a1, a2),
    parameters=(
        Parameter('L', 1.0, 'm', 'half length of the middle link (middle wheel to a joint)'),
        Parameter('R', 1.0, 'm', 'distance from a joint to its outer wheel set'),
        Parameter('m', 1.0, 'kg', 'point mass at each wheel set (does not affect the motion)'),
    ),
    bodies=(
        Body('rear_wheel_set', m, 0, _REAR, a1),
        Body('middle_wheel_set', m, 0, (0, 0), sp.Integer(0)),
        Body('front_wheel_set', m, 0, _FRONT, a2),
    ),
    wheels=(
        Wheel('rear', _REAR, a1),
        Wheel('middle', (0, 0), sp.Integer(0)),
        Wheel('front', _FRONT, a2),
    ),
    joint_limits=((-_LIMIT, _LIMIT), (-_LIMIT, _LIMIT)),
    notes='Standard (counter-clockwise) joint angles of erratum 9; the printed eq. 7.3, A, F '
          'use a clockwise front angle.',
)
