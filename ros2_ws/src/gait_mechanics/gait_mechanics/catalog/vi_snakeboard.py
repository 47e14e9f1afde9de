"""
Variable inertia snakeboard (dissertation Section 7.4.2, Fig. 7.30, eqs. 7.21-7.26, Table 7.11).

Three links joined by two revolute joints: a middle link of length 2L and two outer links of
length R, each with a passive wheel set at its tip whose axle is perpendicular to the link.
The fiber is SE(2), the base the two joint angles (alpha1, alpha2); two no-slip constraints
leave one momentum direction: the system is mixed.

Body frame, base variables and masses (errata.md, "Body frames and base variables", VI
snakeboard): the frame is at the middle of the centre link with x towards the front joint.
The front tip is at ``(L + R cos a1, R sin a1)`` (link orientation theta + alpha1), the back
tip at ``(-L - R cos a2, -R sin a2)`` (the back link points backwards, orientation
theta + alpha2 + pi).  A mass m with inertia j = m R^2 sits at each tip; the wheels roll along
the outer links, pointing away from their joints (directions alpha1 and alpha2 + pi), so the
constraint rows have the signs of (7.21).  The thesis' middle link is massless; a middle-link
mass m_c and inertia j_c (zero by default) are parameters for the Ch. 8 robot.

The printed I and IA are garbled by OCR; erratum 13 gives the reading this model reproduces.
Table 7.11 is used with errata 14-16: the third row of (7.24) is (A^3_1, A^3_2), its D_a is
R^2 times the correct denominator (A = R^2/(2 D_a) [A^i_j]) and Sigma_bar_11 has the last sign
flipped.  Zero lines of F2, G2 and F3, G3 are swapped in the text (erratum 17).

Momentum normalisation: the thesis' Omega = (w1 x w2) / sin(a1 - a2), with w1, w2 the rows
of (7.21) (``momentum_scaling = 1 / sin(a1 - a2)`` times the canonical row w1 x w2; the wheel
directions above give the rows the signs of (7.21), so this is the thesis' Omega, whose third
component is exactly 1).  It reproduces p of (7.23).  p and Gamma are singular on a1 = a2 (and
a1 = a2 + pi), an artefact of the normalisation.  Singular shapes (erratum 18): (+-pi/2, -+pi/2),
and (a, a) with cos a = -R/L when R <= L (for L = R the point (pi, pi)).

Parameter set ``ch8_robot`` (Ch. 8, erratum 22): the real robot has R = 2L, here L = 0.5 and
R = 1, so the tip mass m = 1 and j = m R^2 = 1 keep their defaults.  Its middle link is not
massless: it carries the two joint motors and the sprockets, and the thesis says it added
masses at the outer links to compensate.  No numbers are given; the set uses half a tip mass,
m_c = 0.5, spread along the link like a uniform rod of length 2L, j_c = m_c (2L)^2 / 12 =
1/24.  With R = 2L the (a, a) singular points do not exist.

Joint limits: an outer link folds onto the middle link at +-pi (Ch. 8 mentions interference
between the motors and the middle link); +-165 degrees contains the gaits of Tables 7.14 and
8.1 (up to 135 degrees).
"""

from __future__ import annotations

import math

import sympy as sp

from gait_mechanics.description import Body, Parameter, SystemDescription, symbol, Wheel

__all__ = ['DESCRIPTION']

a1, a2 = symbol('alpha1'), symbol('alpha2')
m, j, L, R = symbol('m'), symbol('j'), symbol('L'), symbol('R')
m_c, j_c = symbol('m_c'), symbol('j_c')

_FRONT = (L + R * sp.cos(a1), R * sp.sin(a1))
_BACK = (-L - R * sp.cos(a2), -R * sp.sin(a2))
_LIMIT = 11 * math.pi / 12

DESCRIPTION = SystemDescription(
    id='vi_snakeboard',
    title='Variable inertia snakeboard',
    section='7.4.2',
    group='SE(2)',
    base=(a1, a2),
    parameters=(
        Parameter('m', 1.0, 'kg', 'mass at each outer-link tip'),
        Parameter('j', 1.0, 'kg m^2', 'inertia at each outer-link tip (the thesis: j = m R^2)'),
        Parameter('L', 1.0, 'm', 'half length of the middle link'),
        Parameter('R', 1.0, 'm', 'length of each outer link, joint to wheel set'),
        Parameter('m_c', 0.0, 'kg', 'mass of the middle link, at its centre (>= 0; 0 in the '
                  'thesis)', positive=False),
        Parameter('j_c', 0.0, 'kg m^2', 'inertia of the middle link about its centre (>= 0; '
                  '0 in the thesis)', positive=False),
    ),
    bodies=(
        Body('middle_link', m_c, j_c, (0, 0), sp.Integer(0)),
        Body('front_tip', m, j, _FRONT, a1),
        Body('back_tip', m, j, _BACK, a2 + sp.pi),
    ),
    wheels=(
        Wheel('front', _FRONT, a1),
        Wheel('back', _BACK, a2 + sp.pi),
    ),
    joint_limits=((-_LIMIT, _LIMIT), (-_LIMIT, _LIMIT)),
    parameter_sets={
        'ch8_robot': {'L': 0.5, 'R': 1.0, 'm': 1.0, 'j': 1.0, 'm_c': 0.5, 'j_c': 1.0 / 24.0},
    },
    momentum_scaling=1 / sp.sin(a1 - a2),
    notes='Frame at the middle of the centre link (errata.md); I, IA per erratum 13; Table '
          '7.11 per errata 14-16; singular shapes per erratum 18; ch8_robot: R = 2L and a '
          'massive middle link (erratum 22).',
)
