"""
Original snakeboard (dissertation Section 7.4.1, Fig. 7.22, eqs. 7.13-7.20, Tables 7.8-7.10).

A board of length 2L with a rotor at its centre and a passive wheel set at each end; the two
wheel sets are steered by equal and opposite angles.  The fiber is SE(2); the base is
(alpha1, alpha2) = (wheel angle, rotor angle relative to the board).  Two no-slip
constraints leave one momentum direction: the system is mixed.

Body frame and bodies (errata.md, "Body frames and base variables", snakeboard): the frame is
at the centre of the board with x along it.  The front wheel set is at (L, 0) and rolls along
alpha1, the back set at (-L, 0) rolls along -alpha1.  Bodies: the board (mass M, inertia J,
at the origin), the rotor (inertia J_r about the origin, orientation theta + alpha2, no mass
of its own: M is the mass of the whole system, as in the thesis) and the two wheel sets
(inertia J_w each, orientations theta +- alpha1).  This reproduces the printed M~ (7.14)
exactly when J + J_r + 2 J_w = M L^2, the thesis' assumption, which the defaults satisfy
(M = 1, L = 1, J_r = 1/2, J_w = 1/8, J = 1/4; erratum 12: the thesis gives no numbers).  J is
kept a parameter of its own so that other boards can be described; the printed closed forms
hold only under the assumption.

Momentum normalisation: Omega = (L cot a1, 0, 1), third component 1
(``momentum_scaling = (0, 0, 1)``), which reproduces p of (7.17); p and Gamma are then
singular at sin a1 = 0, an artefact of the normalisation.  The singular shapes are
alpha1 = +-pi/2 for any alpha2, where both constraints reduce to xi1 = 0 (erratum 9, not in
the thesis).  (7.20) has the wrong sign: rho_dot = +J_r cos a1 a1dot a2dot (erratum 7).

Joint limits: servo-steered wheel sets with 180 degrees of travel, +-90 degrees (the gaits of
Tables 7.9 and 7.10 reach 82 degrees); the rotor is a continuous joint, limited to one turn
either way for its cable.
"""

from __future__ import annotations

import math

import sympy as sp

from gait_mechanics.description import Body, Parameter, SystemDescription, symbol, Wheel

__all__ = ['DESCRIPTION']

a1, a2 = symbol('alpha1'), symbol('alpha2')
M, L, J = symbol('M'), symbol('L'), symbol('J')
J_r, J_w = symbol('J_r'), symbol('J_w')

DESCRIPTION = SystemDescription(
    id='snakeboard',
    title='Snakeboard',
    section='7.4.1',
    group='SE(2)',
    base=(a1, a2),
    parameters=(
        Parameter('M', 1.0, 'kg', 'mass of the whole system'),
        Parameter('L', 1.0, 'm', 'half length of the board (centre to a wheel set)'),
        Parameter('J', 0.25, 'kg m^2', 'inertia of the board; the thesis assumes '
                  'J + J_r + 2 J_w = M L^2'),
        Parameter('J_r', 0.5, 'kg m^2', 'inertia of the rotor'),
        Parameter('J_w', 0.125, 'kg m^2', 'inertia of each wheel set about its pivot'),
    ),
    bodies=(
        Body('board', M, J, (0, 0), sp.Integer(0)),
        Body('rotor', 0, J_r, (0, 0), a2),
        Body('front_wheel_set', 0, J_w, (L, 0), a1),
        Body('back_wheel_set', 0, J_w, (-L, 0), -a1),
    ),
    wheels=(
        Wheel('front', (L, 0), a1),
        Wheel('back', (-L, 0), -a1),
    ),
    joint_limits=((-math.pi / 2, math.pi / 2), (-2 * math.pi, 2 * math.pi)),
    momentum_scaling=(0, 0, 1),
    notes='Frame at the board centre (errata.md); Omega third component 1 (7.17); singular '
          'at alpha1 = +-pi/2 (erratum 9); (7.20) sign per erratum 7.',
)
