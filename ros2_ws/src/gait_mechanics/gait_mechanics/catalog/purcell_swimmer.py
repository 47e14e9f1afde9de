"""
Purcell's three-link swimmer (low Reynolds number; not in the dissertation).

Three slender links of equal length ``length/3`` in a viscous fluid, inertia-free: the
total drag force and torque vanish at every instant, so ``xi = -A(r) r_dot`` (resistive
force theory, :class:`gait_mechanics.description.DragLink`: drag ``c`` per unit length along
a link, ``drag_ratio * c`` across it).  Defaults: total length 1, drag_ratio 2, c = 1.

Conventions: links are numbered tail (1) to head (3) with absolute angles theta_i; the base
variables are ``alpha_i = theta_{i+1} - theta_i`` (counter-clockwise).  The body frame is at
the centre of the middle link with x along it, towards the head.  Hence the middle link has
orientation 0, the head link alpha2 and the tail link -alpha1; with ``a = length/3`` and
``e(q) = (cos q, sin q)`` the link centres are

- tail:   ``(-a/2, 0) - (a/2) e(-alpha1)``;
- middle: ``(0, 0)``;
- head:   ``(a/2, 0) + (a/2) e(alpha2)``.

No bodies are needed: masses do not enter a drag-dominated system.
"""

from __future__ import annotations

import math

import sympy as sp

from gait_mechanics.description import DragLink, Parameter, SystemDescription, symbol

__all__ = ['DESCRIPTION']

a1, a2 = symbol('alpha1'), symbol('alpha2')
length, k, c = symbol('length'), symbol('drag_ratio'), symbol('c')
_a = length / 3
_LIMIT = 11 * math.pi / 12

DESCRIPTION = SystemDescription(
    id='purcell_swimmer',
    title="Purcell's three-link swimmer",
    section='low Reynolds number',
    group='SE(2)',
    base=(a1, a2),
    parameters=(
        Parameter('length', 1.0, 'm', 'total length of the three equal links'),
        Parameter('drag_ratio', 2.0, '', 'lateral over longitudinal drag coefficient'),
        Parameter('c', 1.0, 'N s/m^2', 'longitudinal drag coefficient per unit length'),
    ),
    bodies=(),
    drag=(
        DragLink('tail', _a, (-_a / 2 - _a / 2 * sp.cos(a1), _a / 2 * sp.sin(a1)), -a1, c, k),
        DragLink('middle', _a, (0, 0), sp.Integer(0), c, k),
        DragLink('head', _a, (_a / 2 + _a / 2 * sp.cos(a2), _a / 2 * sp.sin(a2)), a2, c, k),
    ),
    joint_limits=((-_LIMIT, _LIMIT), (-_LIMIT, _LIMIT)),
    notes='Body frame at the middle link centre, x towards the head; alpha_i = theta_{i+1} - '
          'theta_i, links tail to head; resistive force theory.',
)
