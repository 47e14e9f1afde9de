"""
Kinematics at the identity: the reduced mass matrix and the reduced constraints.

By left invariance (Section 3.2) the kinetic energy and the wheel constraints can be written
at g = e.  Every body velocity is linear in ``(xi, r_dot)``: its Jacobian columns are the
Lie-algebra basis element applied to the body's point (fiber directions) and the partial
derivatives of its position (base directions).  The reduced mass matrix (eq. 3.18, the
Hessian of the kinetic energy in ``(xi, r_dot)``) is then
``M~ = sum_b m_b Jv_b^T Jv_b + Jw_b^T J_b Jw_b`` and the wheel rows are the components of
the contact-point velocity perpendicular to the rolling direction (Section 3.3).
"""

from __future__ import annotations

import sympy as sp

from gait_mechanics.description import Body, DragLink, SystemDescription, Wheel
from gait_mechanics.errors import ModelError
import contextlib

__all__ = ['body_jacobians', 'constraint_rows', 'fiber_dim', 'reduced_mass_matrix',
           'resistance_matrix', 'tidy']

_FIBER_DIM = {'SE(2)': 3, 'SO(2)': 1, 'SO(3)': 3}


def fiber_dim(group: str) -> int:
    """Return l, the dimension of the fiber group called ``group``."""
    return _FIBER_DIM[group]


def tidy(expr: sp.Expr, *, budget: int = 150, trig: bool = True) -> sp.Expr:
    """
    Return a cheaply simplified form of ``expr``: expand, then trigsimp, each if small.

    ``simplify`` is avoided on purpose (cost); large expressions are left as they are and
    the compiled evaluators rely on common-subexpression elimination.
    """
    if sp.count_ops(expr) > 4 * budget:
        return expr
    expr = sp.expand(expr)
    if trig and sp.count_ops(expr) <= budget:
        with contextlib.suppress(TypeError, ValueError, NotImplementedError, RecursionError):
            expr = sp.trigsimp(expr)
    return expr


def _planar_point_jacobian(group: str, point: tuple[sp.Expr, ...],
                           base: tuple[sp.Symbol, ...]) -> sp.Matrix:
    """Return the 2 x (l + m) Jacobian of a planar point's velocity at g = e."""
    px, py = point
    if group == 'SE(2)':
        fiber = sp.Matrix([[1, 0, -py], [0, 1, px]])
    else:  # SO(2)
        fiber = sp.Matrix([[-py], [px]])
    shape = sp.Matrix([[sp.diff(px, r) for r in base], [sp.diff(py, r) for r in base]])
    return fiber.row_join(shape)


def body_jacobians(desc: SystemDescription, body: Body) -> tuple[sp.Matrix, sp.Matrix]:
    """
    Return the velocity Jacobians (Jv, Jw) of a body at g = e.

    ``v = Jv [xi; r_dot]`` is the COM velocity in the fiber frame; ``w = Jw [xi; r_dot]`` the
    angular velocity (planar: a 1 x (l+m) row; spatial: 3 x (l+m), in the body's own frame).
    """
    base = desc.base
    if desc.group in ('SE(2)', 'SO(2)'):
        Jv = _planar_point_jacobian(desc.group, body.position, base)
        lfib = fiber_dim(desc.group)
        fiber_w = [0] * (lfib - 1) + [1]
        Jw = sp.Matrix([fiber_w + [sp.diff(body.orientation, r) for r in base]])
        return Jv, Jw
    p = sp.Matrix(body.position)
    hat_p = sp.Matrix([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    Jv = (-hat_p).row_join(p.jacobian(sp.Matrix(base)))
    R = sp.Matrix(body.orientation)
    cols = [sp.eye(3)]
    for r in base:
        W = sp.diff(R, r) * R.T  # hat of the relative spatial angular velocity
        cols.append(sp.Matrix([W[2, 1], W[0, 2], W[1, 0]]))
    Jw_fiber = sp.Matrix.hstack(*cols)
    Jw = R.T * Jw_fiber
    return Jv, Jw


def reduced_mass_matrix(desc: SystemDescription, *, trig: bool = True) -> sp.Matrix:
    """
    Return the reduced mass matrix ``M~ = [[I, IA], [IA^T, m]]`` (eq. 3.18), (l+m) square.

    The entries are tidied (expanded, trigsimp'd when small and ``trig``) but not
    ``simplify``'d.
    """
    n = fiber_dim(desc.group) + len(desc.base)
    M = sp.zeros(n, n)
    for body in desc.bodies:
        Jv, Jw = body_jacobians(desc, body)
        M += body.mass * (Jv.T * Jv)
        if body.spatial:
            M += Jw.T * sp.Matrix(body.inertia) * Jw
        else:
            M += body.inertia * (Jw.T * Jw)
    return M.applyfunc(lambda e: tidy(e, trig=trig))


def link_jacobian(desc: SystemDescription, link: DragLink) -> sp.Matrix:
    """
    Return the 3 x (l + m) Jacobian of a drag link's body velocity (u, v, omega) at g = e.

    (u, v) is its centre's velocity along and across the link (in the link's own frame),
    omega its angular velocity.
    """
    J = _planar_point_jacobian(desc.group, link.position, desc.base)
    c, s = sp.cos(link.orientation), sp.sin(link.orientation)
    lfib = fiber_dim(desc.group)
    Jw = sp.Matrix([[0] * (lfib - 1) + [1] + [sp.diff(link.orientation, r) for r in desc.base]])
    return sp.Matrix.vstack(sp.Matrix([[c, s], [-s, c]]) * J, Jw)


def resistance_matrix(desc: SystemDescription) -> sp.Matrix:
    """
    Return the viscous analogue of eq. 3.18: ``D~ = sum_i J_i^T D_i J_i``, (l+m) square.

    ``D_i = diag(c l, drag_ratio c l, drag_ratio c l^3/12)`` is link i's resistance in its own
    frame (resistive force theory, :class:`~gait_mechanics.description.DragLink`), so that the
    drag force and torque on the whole system, in the fiber frame about its origin, are
    ``-[I_d IA_d] [xi; r_dot]`` and the dissipated power is ``[xi; r_dot]^T D~ [xi; r_dot]``.
    """
    n = fiber_dim(desc.group) + len(desc.base)
    D = sp.zeros(n, n)
    for link in desc.drag:
        J = link_jacobian(desc, link)
        L, c, k = link.length, link.c, link.drag_ratio
        Di = sp.diag(c * L, k * c * L, k * c * L ** 3 / 12)
        D += J.T * Di * J
    return D.applyfunc(lambda e: tidy(e, trig=False))


def _wheel_row(desc: SystemDescription, wheel: Wheel, trig: bool = True) -> sp.Matrix:
    J = _planar_point_jacobian(desc.group, wheel.point, desc.base)
    normal = sp.Matrix([[-sp.sin(wheel.direction), sp.cos(wheel.direction)]])
    return (normal * J).applyfunc(lambda e: tidy(e, trig=trig))


def constraint_rows(desc: SystemDescription, *, trig: bool = True
                    ) -> tuple[sp.Matrix, sp.Matrix]:
    """
    Return ``(omega_xi, omega_r)``: one row per wheel, ``omega_xi xi + omega_r r_dot = 0``.

    :raises ModelError: if the fiber is not planar and there are wheels.
    """
    lfib, m = fiber_dim(desc.group), len(desc.base)
    if not desc.wheels:
        return sp.zeros(0, lfib), sp.zeros(0, m)
    if desc.group not in ('SE(2)', 'SO(2)'):
        raise ModelError(f'system {desc.id}: wheels need a planar fiber, got {desc.group}.')
    rows = sp.Matrix.vstack(*[_wheel_row(desc, w, trig) for w in desc.wheels])
    return rows[:, :lfib], rows[:, lfib:]
