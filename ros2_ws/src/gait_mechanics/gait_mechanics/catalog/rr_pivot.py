"""
Pivoting dynamic model of the RR robot (dissertation Section 7.1.2, Fig. 7.6, Table 7.3).

A middle link of length 2L pivots about its centre on a spherical joint; two outer links of
length R turn about the middle link's axis (revolute joints at its ends), in planes
perpendicular to it.  The fiber is SO(3) with L_g = Rz(gamma) Ry(beta) Rx(alpha); the body
frame sits at the pivot with x along the middle link.  The base variables (alpha1, alpha2)
are the angles of the outer links about the body x axis, measured from the body y axis
(counter-clockwise about +x).  All masses are point masses m; nothing rolls, so the system is
purely mechanical (it starts at rest).

Mass placement (errata.md, "Conventions", and erratum 5):

- ``m`` at each end of the middle link, ``(+L, 0, 0)`` and ``(-L, 0, 0)``;
- ``m`` at each outer-link tip, ``(L, R cos a1, R sin a1)`` and ``(-L, R cos a2, R sin a2)``;
- the fifth mass ``m`` at ``(0, 0, L)``, a distance L along the body z axis.

The text places the fifth mass "in the middle" of the centre link, i.e. at the pivot, where
it carries no kinetic energy; the printed locked inertia needs it at (0, 0, L) (erratum 5).
Under the literal reading every middle-link mass lies on the x axis, the middle link turns
about x at no cost and the robot cannot reorient with any closed gait.

The printed blocks I, IA and m are twice the ones of these unit masses (erratum 5: "multiplied
by an overall factor 2"); this catalog keeps the physical masses m (the Lagrangian 7.2 with
its factor 1/2), so the derived blocks are half the printed ones.  The factor cancels in
A = I^-1 IA.  The printed I is read as erratum 5 says: ``2(5L^2+R^2) - R^2(cos 2a1 + cos
2a2)`` for the garbled ``(5L^2+R^2)/0.5 - (cos 2a1 + cos 2a2)/R^-2``, and ``sin(2 alpha1)`` for
``sin(2 R_1)``.  Table 7.3 is used with erratum 6 (its D, its lost line-break operators and
its L/R prefactors).

Joint limits: the outer links turn in planes perpendicular to the middle link and meet
nothing (the fifth mass sits on a mast at the pivot, between them), so the joints are
continuous; the limits of one turn either way stand for the cables of the joint motors.  The
gaits of Table 7.4 stay within [-0.5, 3.7] rad.
"""

from __future__ import annotations

import math

import sympy as sp

from gait_mechanics.description import Body, Parameter, SystemDescription, symbol

__all__ = ['DESCRIPTION']

a1, a2 = symbol('alpha1'), symbol('alpha2')
m, L, R = symbol('m'), symbol('L'), symbol('R')

_ZERO_INERTIA = sp.zeros(3, 3)


def _rx(angle: sp.Expr) -> sp.Matrix:
    """Return the rotation about the x axis by ``angle``."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def _point(name: str, position: tuple[sp.Expr, ...], orientation: sp.Matrix) -> Body:
    """Return a point mass m at ``position``."""
    return Body(name, m, _ZERO_INERTIA, position, orientation)


DESCRIPTION = SystemDescription(
    id='rr_pivot',
    title='Pivoting dynamic model of the RR robot',
    section='7.1.2',
    group='SO(3)',
    base=(a1, a2),
    parameters=(
        Parameter('m', 1.0, 'kg', 'each of the five point masses'),
        Parameter('L', 1.0, 'm', 'half length of the middle link (and height of the fifth '
                  'mass above the pivot)'),
        Parameter('R', 1.0, 'm', 'length of each outer link'),
    ),
    bodies=(
        _point('middle_front_end', (L, 0, 0), sp.eye(3)),
        _point('middle_rear_end', (-L, 0, 0), sp.eye(3)),
        _point('front_tip', (L, R * sp.cos(a1), R * sp.sin(a1)), _rx(a1)),
        _point('rear_tip', (-L, R * sp.cos(a2), R * sp.sin(a2)), _rx(a2)),
        _point('mast', (0, 0, L), sp.eye(3)),
    ),
    joint_limits=((-2 * math.pi, 2 * math.pi), (-2 * math.pi, 2 * math.pi)),
    notes='Fifth mass at (0, 0, L) (erratum 5); derived blocks are half the printed ones, A '
          'is unaffected; Table 7.3 with erratum 6.',
)
