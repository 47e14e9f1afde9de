"""
Full constrained Lagrange-d'Alembert dynamics in inertial coordinates (independent route).

This module does not use the reduction (:mod:`gait_mechanics.reduction`) at all. From the
bodies and wheels of a :class:`~gait_mechanics.description.SystemDescription` it builds, with
sympy, the inertial positions and orientations of every body as functions of the full
configuration q = (g coordinates, r): for SE(2) ``P = (x, y) + R(theta) p(r)``, for SO(2)
``P = R(theta) p(r)``, for SO(3) ``P = Rz(gamma) Ry(beta) Rx(alpha) p(r)`` (errata, 7.1.2).
The generalized inertial force of a body is (d'Alembert)

- point part: ``m J^T (J q_ddot + b)`` with ``J = dP/dq`` and ``b = (dJ/dt) q_dot``;
- planar rotation: ``j grad(phi) (grad(phi) . q_ddot + c)`` with phi the inertial angle;
- spatial rotation: ``E^T (I (E q_ddot + c) + w x I w)`` (Euler's equations) with the body
  angular velocity ``w = E(q) q_dot`` and ``c = (dE/dt) q_dot``.

Summing gives ``M(q) q_ddot + h(q, q_dot)``. Each wheel adds the Pfaffian no-slip row
``W_w(q) q_dot = n_w . dC_w/dt = 0`` (n_w the normal of the rolling direction at the contact
point C_w). With the shape r(t) prescribed (the base forces are whatever it takes), the fiber
accelerations and the multipliers solve::

    [ M_gg  -W_g^T ] [g_ddot]   [ -(M_gr r_ddot + h_g) ]
    [ W_g     0    ] [lambda] = [ -(W_r r_ddot + Wdot q_dot) ]

Initial fiber velocity: the constraints hold and the momentum conjugate to every
constraint-compatible fiber direction is zero (N^T dL/dg_dot = 0, N spanning ker W_g); for a
system without wheels this is the zero total momentum of a floating or pivoting body at rest.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import sympy as sp

from gait_mechanics.description import SystemDescription
from gait_mechanics.errors import GaitError

__all__ = ['FullDynamics', 'build_full_dynamics']


def _rot2(th: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[sp.cos(th), -sp.sin(th)], [sp.sin(th), sp.cos(th)]])


def _rz(a: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


def _ry(a: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])


def _rx(a: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


@dataclass(frozen=True)
class FullDynamics:
    """
    Numeric full dynamics of one system with fixed parameter values.

    :param system_id: catalog id.
    :param group: 'SE(2)', 'SO(2)' or 'SO(3)'.
    :param nl: fiber dimension l.
    :param m: base dimension.
    :param n_wheels: number of Pfaffian rows.
    :param terms: ``terms(q, q_dot) -> (M, h, W, Wdot_qdot)`` with shapes
        (n, n), (n,), (c, n), (c,).
    :param positions: ``positions(q) -> (B, 2 or 3)`` inertial body positions.
    :param masses: body masses, shape (B,).
    :param inertias: planar body inertias (B,) or None for spatial systems.
    :param angles: ``angles(q) -> (B,)`` inertial body angles (planar) or None.
    """

    system_id: str
    group: str
    nl: int
    m: int
    n_wheels: int
    terms: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, ...]]
    positions: Callable[[np.ndarray], np.ndarray]
    masses: np.ndarray
    inertias: np.ndarray | None
    angles: Callable[[np.ndarray], np.ndarray] | None

    def initial_fiber_velocity(self, q: np.ndarray, r_dot: np.ndarray) -> np.ndarray:
        """
        Return g_dot at rest-momentum: W q_dot = 0 and N^T dL/dg_dot = 0 (N spans ker W_g).

        :param q: full configuration (nl + m,).
        :param r_dot: shape velocity (m,).
        :returns: fiber coordinate rates (nl,).
        """
        nl = self.nl
        qd0 = np.concatenate([np.zeros(nl), r_dot])
        M, _h, W, _w = self.terms(q, qd0)
        rows = []
        rhs = []
        if self.n_wheels:
            Wg, Wr = W[:, :nl], W[:, nl:]
            _u, s, vt = np.linalg.svd(Wg)
            rank = int(np.sum(s > 1e-10 * max(1.0, s[0])))
            rows.append(Wg)
            rhs.append(-Wr @ r_dot)
            N = vt[rank:].T
        else:
            N = np.eye(nl)
        if N.shape[1]:
            rows.append(N.T @ M[:nl, :nl])
            rhs.append(-N.T @ M[:nl, nl:] @ r_dot)
        A = np.vstack(rows)
        b = np.concatenate(rhs)
        sol, *_ = np.linalg.lstsq(A, b, rcond=None)
        return sol

    def fiber_acceleration(self, q: np.ndarray, q_dot: np.ndarray,
                           r_ddot: np.ndarray) -> np.ndarray:
        """
        Return g_ddot from the constrained equations with the shape acceleration prescribed.

        :raises GaitError: if the constraint/mass block is singular.
        """
        nl = self.nl
        M, h, W, w = self.terms(q, q_dot)
        Mgg, Mgr = M[:nl, :nl], M[:nl, nl:]
        rhs_g = -(Mgr @ r_ddot + h[:nl])
        if not self.n_wheels:
            return np.linalg.solve(Mgg, rhs_g)
        Wg, Wr = W[:, :nl], W[:, nl:]
        c = W.shape[0]
        K = np.zeros((nl + c, nl + c))
        K[:nl, :nl] = Mgg
        K[:nl, nl:] = -Wg.T
        K[nl:, :nl] = Wg
        rhs = np.concatenate([rhs_g, -(Wr @ r_ddot + w)])
        try:
            sol = np.linalg.solve(K, rhs)
        except np.linalg.LinAlgError:
            raise GaitError(f'{self.system_id}: constrained mass matrix is singular at '
                            f'q = {np.round(q, 6).tolist()}.') from None
        return sol[:nl]


def _lambdify(args: list[sp.Symbol], exprs: list[sp.Expr]) -> Callable[..., list[float]]:
    return sp.lambdify(args, exprs, modules='numpy', cse=True)


def build_full_dynamics(description: SystemDescription,
                        params: Mapping[str, float]) -> FullDynamics:
    """
    Derive and compile the full dynamics of ``description`` with parameter values ``params``.

    :param description: the system.
    :param params: every parameter's value (``description.resolve_parameters(...)``).
    :returns: the compiled :class:`FullDynamics`.
    """
    subs = {p.symbol: sp.Float(float(params[p.name])) for p in description.parameters}

    def val(e: sp.Expr) -> sp.Expr:
        return e.xreplace(subs)

    group = description.group
    base = list(description.base)
    m = len(base)
    if group == 'SE(2)':
        fib = list(sp.symbols('q_x q_y q_th', real=True))
    elif group == 'SO(2)':
        fib = [sp.Symbol('q_th', real=True)]
    else:
        fib = list(sp.symbols('q_al q_be q_ga', real=True))
    nl = len(fib)
    q = fib + base
    qd = list(sp.symbols(f'qd0:{nl + m}', real=True))
    qd_vec = sp.Matrix(qd)
    n = nl + m
    M = sp.zeros(n, n)
    h = sp.zeros(n, 1)
    pos_exprs: list[sp.Expr] = []
    ang_exprs: list[sp.Expr] = []
    masses, inertias = [], []
    if group == 'SO(3)':
        Rg = _rz(fib[2]) * _ry(fib[1]) * _rx(fib[0])
    for body in description.bodies:
        mass = float(val(body.mass))
        masses.append(mass)
        p = sp.Matrix([val(c) for c in body.position])
        if group == 'SE(2)':
            P = sp.Matrix([fib[0], fib[1]]) + _rot2(fib[2]) * p
        elif group == 'SO(2)':
            P = _rot2(fib[0]) * p
        else:
            P = Rg * p
        pos_exprs.extend(list(P))
        J = P.jacobian(q)
        b = (J * qd_vec).jacobian(q) * qd_vec
        M += mass * J.T * J
        h += mass * J.T * b
        if group in ('SE(2)', 'SO(2)'):
            j = float(val(body.inertia))
            inertias.append(j)
            phi = fib[-1] + val(body.orientation)
            ang_exprs.append(phi)
            gphi = sp.Matrix([[sp.diff(phi, v) for v in q]])
            c = (gphi * qd_vec).jacobian(q) * qd_vec
            M += j * gphi.T * gphi
            h += j * gphi.T * c
        else:
            Ri = Rg * body.orientation.xreplace(subs)
            Rdot = sp.zeros(3, 3)
            for k, v in enumerate(q):
                Rdot += sp.diff(Ri, v) * qd[k]
            Wm = Ri.T * Rdot
            w = sp.Matrix([Wm[2, 1], Wm[0, 2], Wm[1, 0]])
            E = w.jacobian(qd)
            cvec = w.jacobian(q) * qd_vec
            Ib = body.inertia.xreplace(subs)
            M += E.T * Ib * E
            h += E.T * (Ib * cvec + w.cross(Ib * w))
    W_rows: list[sp.Matrix] = []
    wdot: list[sp.Expr] = []
    for wheel in description.wheels:
        if group != 'SE(2)':
            raise GaitError(f'{description.id}: wheels need an SE(2) fiber, got {group}.')
        pt = sp.Matrix([val(c) for c in wheel.point])
        C = sp.Matrix([fib[0], fib[1]]) + _rot2(fib[2]) * pt
        psi = fib[2] + val(wheel.direction)
        nrm = sp.Matrix([-sp.sin(psi), sp.cos(psi)])
        row = nrm.T * C.jacobian(q)
        W_rows.append(row)
        wdot.append(((row * qd_vec).jacobian(q) * qd_vec)[0, 0])
    c = len(W_rows)
    W = sp.Matrix.vstack(*W_rows) if c else sp.zeros(0, n)
    exprs = list(M) + list(h) + list(W) + wdot
    f = _lambdify([*q, *qd], exprs)
    fpos = _lambdify(q, pos_exprs)
    fang = _lambdify(q, ang_exprs) if ang_exprs else None
    dim = 2 if group in ('SE(2)', 'SO(2)') else 3
    nb = len(description.bodies)

    def terms(qv: np.ndarray, qdv: np.ndarray) -> tuple[np.ndarray, ...]:
        out = np.array(f(*qv, *qdv), dtype=float)
        Mv = out[:n * n].reshape(n, n)
        hv = out[n * n:n * n + n]
        Wv = out[n * n + n:n * n + n + c * n].reshape(c, n)
        wv = out[n * n + n + c * n:]
        return Mv, hv, Wv, wv

    def positions(qv: np.ndarray) -> np.ndarray:
        qv = np.asarray(qv, dtype=float)
        vals = fpos(*qv)
        arr = np.array([np.broadcast_to(v, qv.shape[1:]) for v in vals], dtype=float)
        return arr.reshape(nb, dim, *qv.shape[1:])

    def _angles(qv: np.ndarray) -> np.ndarray:
        qv = np.asarray(qv, dtype=float)
        vals = fang(*qv)
        return np.array([np.broadcast_to(v, qv.shape[1:]) for v in vals], dtype=float)

    angles = _angles if fang is not None else None

    return FullDynamics(description.id, group, nl, m, c, terms, positions,
                        np.asarray(masses), np.asarray(inertias) if inertias else None, angles)
