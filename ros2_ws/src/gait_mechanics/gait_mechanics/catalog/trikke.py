"""
Simplified Trikke (dissertation Section 7.3, Fig. 7.17, eqs. 7.4-7.12, Table 7.7).

Two links of lengths L and R joined by a revolute joint, with a passive wheel set at the
far end of each; each wheel rolls along its own link.  The fiber is SE(2), the base is the
single inter-link angle alpha1 (m = 1), so no closed base curve encloses area: the system is
mixed with one momentum variable and purely dynamic (no height functions).

Body frame and masses (errata.md, "Body frames and base variables", Trikke): the frame sits
at the wheel of link L with x along link L towards the joint at (L, 0); alpha1 is the angle
of link R relative to link L.  Link L's mass M_L and inertia J_L sit at the origin; link R's
M_R and J_R at its wheel, ``(L + R cos a1, R sin a1)``, with orientation ``theta + alpha1``.
These reproduce the printed I, IA, m (7.5, 7.6) and the constraints (7.7).

Parameters: the thesis' substitution M_L = lambda_M, J_L = lambda_J, L = lambda_L,
M_R = J_R = R = 1 with (lambda_M, lambda_J, lambda_L) = (1/3, 3, 2) (Fig. 7.18) gives the
defaults; the parameters keep their physical names.

Momentum normalisation: Omega = ((R + L cos a1)/sin a1, 0, 1), third component 1
(``momentum_scaling = (0, 0, 1)``), which reproduces p of (7.8).  With it p and Gamma are
singular where sin a1 = 0, an artefact of the normalisation (rho, Gamma_bar and Sigma stay
regular); the shapes are singular only if also R + L cos a1 = 0, which needs L = R
(erratum 6; never for the defaults).  Printed forms used with errata 2-4: Gamma's third
component is 2 sin^2 a1 / D_a, (7.12) has one numerator, and the printed Delta is
(b^2 - 4ac)/4.

Joint limits: link R folds back onto link L at +-pi; +-165 degrees leaves room for the gait
phi2 of Table 7.7, which reaches 150 degrees.
"""

from __future__ import annotations

import math

import sympy as sp

from gait_mechanics.description import Body, Parameter, SystemDescription, symbol, Wheel

__all__ = ['DESCRIPTION']

a1 = symbol('alpha1')
M_L, J_L, L = symbol('M_L'), symbol('J_L'), symbol('L')
M_R, J_R, R = symbol('M_R'), symbol('J_R'), symbol('R')

_TIP = (L + R * sp.cos(a1), R * sp.sin(a1))
_LIMIT = 11 * math.pi / 12

DESCRIPTION = SystemDescription(
    id='trikke',
    title='Simplified Trikke',
    section='7.3',
    group='SE(2)',
    base=(a1,),
    parameters=(
        Parameter('M_L', 1.0 / 3.0, 'kg', 'mass of link L with its wheels (lambda_M)'),
        Parameter('J_L', 3.0, 'kg m^2', 'inertia of link L with its wheels (lambda_J)'),
        Parameter('L', 2.0, 'm', 'length of link L, wheel to joint (lambda_L)'),
        Parameter('M_R', 1.0, 'kg', 'mass of link R with its wheels'),
        Parameter('J_R', 1.0, 'kg m^2', 'inertia of link R with its wheels'),
        Parameter('R', 1.0, 'm', 'length of link R, joint to wheel'),
    ),
    bodies=(
        Body('link_L', M_L, J_L, (0, 0), sp.Integer(0)),
        Body('link_R', M_R, J_R, _TIP, a1),
    ),
    wheels=(
        Wheel('wheel_L', (0, 0), sp.Integer(0)),
        Wheel('wheel_R', _TIP, a1),
    ),
    joint_limits=((-_LIMIT, _LIMIT),),
    momentum_scaling=(0, 0, 1),
    notes='Frame at the wheel of link L (errata.md); Omega third component 1 (7.8); Gamma, '
          '(7.12) and Delta read with errata 2-4.',
)
