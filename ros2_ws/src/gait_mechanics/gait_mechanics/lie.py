"""
Lie groups used as fibers: SE(2), SO(2) and SO(3) (numpy only).

Group elements are handled in their *coordinates* q (the fiber coordinates of the thesis):
SE(2) ``(x, y, theta)``, SO(2) ``(theta,)``, SO(3) ``(alpha, beta, gamma)`` with
``L_g = Rz(gamma) Ry(beta) Rx(alpha)`` (errata, 7.1.2).  ``matrix(q)`` and ``coords(g)``
convert to and from the matrix representation.  Lie-algebra elements xi are body velocities
in the basis of the coordinates at the identity, so that ``g_dot = T_e L_g xi`` reads
``G_dot = G hat(xi)`` for the matrix G of g:

- SE(2): ``hat(xi) = [[0, -xi3, xi1], [xi3, 0, xi2], [0, 0, 0]]``, so
  ``x_dot = cos(theta) xi1 - sin(theta) xi2``, ``y_dot = sin(theta) xi1 + cos(theta) xi2``,
  ``theta_dot = xi3`` (errata 3: eq. 7.1 prints T_e L_g under the label T_g L_{g^-1}).
- SO(2): ``hat(xi) = [[0, -xi], [xi, 0]]``.
- SO(3): ``hat(xi)`` the cross-product matrix; xi is the body angular velocity.

Every function accepts leading batch dimensions (``q`` of shape ``(..., dim)``) unless said
otherwise.  :meth:`LieGroup.integrate` integrates ``g_dot = T_e L_g xi(t)`` with a
fourth-order Magnus (Lie-group) integrator that is exact for piecewise-constant xi.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from gait_mechanics.errors import ModelError

__all__ = [
    'GROUPS',
    'SE2',
    'SO2',
    'SO3',
    'GroupTrajectory',
    'LieGroup',
    'group_by_name',
]

_SMALL = 1e-8


class GroupTrajectory(NamedTuple):
    """Samples of a fiber trajectory: times ``t`` (N,) and coordinates ``q`` (N, dim)."""

    t: np.ndarray
    q: np.ndarray


def _as_array(value: object, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ModelError(f'{name} must be finite, got {value!r}.')
    return arr


@dataclass(frozen=True)
class LieGroup:
    """
    Matrix Lie group used as a fiber, handled in its coordinates.

    Subclasses implement the group-specific maps; the base class provides composition,
    inverse, the lifted actions and the Lie-group integrators from them.
    """

    name: str
    dim: int
    coordinates: tuple[str, ...]
    matrix_size: int
    #: Indices of the coordinates that are angles (unwrapped along trajectories).
    angle_indices: tuple[int, ...]

    # -- representation -------------------------------------------------------------------
    def identity(self) -> np.ndarray:
        """Return the coordinates of the identity element, shape (dim,)."""
        return np.zeros(self.dim)

    def matrix(self, q: object) -> np.ndarray:
        """Return the matrix of the element with coordinates q, shape (..., n, n)."""
        raise NotImplementedError

    def coords(self, g: object) -> np.ndarray:
        """Return the coordinates of the group matrix g, shape (..., dim)."""
        raise NotImplementedError

    def hat(self, xi: object) -> np.ndarray:
        """Return the Lie-algebra matrix of the body velocity xi, shape (..., n, n)."""
        raise NotImplementedError

    def vee(self, X: object) -> np.ndarray:
        """Return the coordinates of the Lie-algebra matrix X (inverse of :meth:`hat`)."""
        raise NotImplementedError

    def ad(self, xi: object) -> np.ndarray:
        """Return the matrix of ``eta -> [xi, eta]`` in algebra coordinates, (..., dim, dim)."""
        raise NotImplementedError

    @property
    def structure_constants(self) -> np.ndarray:
        """Return c with ``[E_i, E_j] = sum_k c[k, i, j] E_k`` (shape (dim, dim, dim))."""
        basis = np.eye(self.dim)
        c = np.zeros((self.dim, self.dim, self.dim))
        for i in range(self.dim):
            c[:, i, :] = self.ad(basis[i])
        return c

    def _to_matrix(self, g: object) -> np.ndarray:
        return self.matrix(np.asarray(g, dtype=float))

    # -- group operations (coordinates in, coordinates out) ---------------------------------
    def compose(self, g: object, h: object) -> np.ndarray:
        """Return the coordinates of ``g h`` (g, h given as coordinates)."""
        return self.coords(self.matrix(g) @ self.matrix(h))

    def inverse(self, g: object) -> np.ndarray:
        """Return the coordinates of ``g^-1``."""
        return self.coords(np.linalg.inv(self.matrix(g)))

    def exp(self, xi: object) -> np.ndarray:
        """Return the coordinates of the group exponential of the body velocity xi."""
        return self.coords(self.exp_matrix(xi))

    def exp_matrix(self, xi: object) -> np.ndarray:
        """Return the matrix ``exp(hat(xi))``, shape (..., n, n)."""
        raise NotImplementedError

    def log(self, g: object) -> np.ndarray:
        """Return xi with ``exp(xi) = g`` (principal branch), g given as coordinates."""
        raise NotImplementedError

    # -- lifted actions ---------------------------------------------------------------------
    def lifted_action(self, q: object) -> np.ndarray:
        """
        Return ``T_g L_{g^-1}`` as a matrix mapping coordinate rates to body velocity.

        ``xi = lifted_action(q) @ q_dot`` (errata 3 gives the SE(2) form
        ``[[cos th, sin th, 0], [-sin th, cos th, 0], [0, 0, 1]]``).

        :param q: group coordinates, shape (..., dim).
        :returns: array of shape (..., dim, dim).
        """
        return np.linalg.inv(self.body_to_rates(q))

    def body_to_rates(self, q: object) -> np.ndarray:
        """Return ``T_e L_g``: the matrix mapping body velocity xi to coordinate rates."""
        return np.linalg.inv(self.lifted_action(q))

    # -- integration ------------------------------------------------------------------------
    def step(self, g: object, xi: object, dt: float) -> np.ndarray:
        """Return ``g exp(xi dt)``: the exact flow of constant body velocity xi over dt."""
        xi_arr = _as_array(xi, 'xi') * float(dt)
        return self.coords(self._to_matrix(g) @ self.exp_matrix(xi_arr))

    def integrate(self, g0: object, xi_fn: Callable[[float], object], t0: float, t1: float,
                  *, steps: int = 200, t_eval: object | None = None) -> GroupTrajectory:
        """
        Integrate ``g_dot = T_e L_g xi(t)`` with a fourth-order Magnus method.

        Each step of length h uses the two Gauss-Legendre nodes and
        ``Omega = h/2 (xi_a + xi_b) + sqrt(3) h^2/12 [xi_a, xi_b]``, then ``g <- g exp(Omega)``:
        exact for constant xi, fourth order for smooth xi, and the result stays on the group.

        :param g0: initial coordinates, shape (dim,).
        :param xi_fn: body velocity as a function of time, returning shape (dim,).
        :param t0: start time.
        :param t1: end time (may be less than t0).
        :param steps: number of equal steps (ignored when t_eval is given, then each interval
            between consecutive t_eval samples is split into ``ceil(steps / len)`` steps).
        :param t_eval: optional increasing sample times starting at t0.
        :returns: :class:`GroupTrajectory` with angle coordinates unwrapped.
        :raises ModelError: on non-finite input or steps < 1.
        """
        if int(steps) < 1:
            raise ModelError(f'steps must be at least 1, got {steps!r}.')
        g = self._to_matrix(_as_array(g0, 'g0'))
        if t_eval is None:
            times = np.linspace(float(t0), float(t1), int(steps) + 1)
            sub = 1
        else:
            times = _as_array(t_eval, 't_eval').ravel()
            if times.size == 0 or abs(times[0] - float(t0)) > 1e-12:
                raise ModelError(f't_eval must start at t0={t0!r}, got {t_eval!r}.')
            sub = max(1, int(np.ceil(int(steps) / max(1, times.size - 1))))
        out = np.empty((times.size, self.dim))
        out[0] = self.coords(g)
        c = 0.5 - np.sqrt(3.0) / 6.0
        for n in range(times.size - 1):
            ta, tb = times[n], times[n + 1]
            h = (tb - ta) / sub
            for s in range(sub):
                t = ta + s * h
                xa = _as_array(xi_fn(t + c * h), 'xi_fn(t)')
                xb = _as_array(xi_fn(t + (1.0 - c) * h), 'xi_fn(t)')
                omega = 0.5 * h * (xa + xb) + (np.sqrt(3.0) / 12.0) * h * h * (
                    self.ad(xa) @ xb)
                g = g @ self.exp_matrix(omega)
            out[n + 1] = self.coords(g)
        if self.angle_indices:
            idx = list(self.angle_indices)
            out[:, idx] = np.unwrap(out[:, idx], axis=0)
        return GroupTrajectory(times, out)


def _rot2(theta: np.ndarray) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


class _SE2(LieGroup):
    """The special Euclidean group of the plane, coordinates (x, y, theta)."""

    def matrix(self, q: object) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        out = np.zeros((*q.shape[:-1], 3, 3))
        out[..., :2, :2] = _rot2(q[..., 2])
        out[..., 0, 2] = q[..., 0]
        out[..., 1, 2] = q[..., 1]
        out[..., 2, 2] = 1.0
        return out

    def coords(self, g: object) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        return np.stack([g[..., 0, 2], g[..., 1, 2], np.arctan2(g[..., 1, 0], g[..., 0, 0])],
                        -1)

    def hat(self, xi: object) -> np.ndarray:
        xi = np.asarray(xi, dtype=float)
        out = np.zeros((*xi.shape[:-1], 3, 3))
        out[..., 0, 1] = -xi[..., 2]
        out[..., 1, 0] = xi[..., 2]
        out[..., 0, 2] = xi[..., 0]
        out[..., 1, 2] = xi[..., 1]
        return out

    def vee(self, X: object) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        return np.stack([X[..., 0, 2], X[..., 1, 2], X[..., 1, 0]], -1)

    def ad(self, xi: object) -> np.ndarray:
        xi = np.asarray(xi, dtype=float)
        out = np.zeros((*xi.shape[:-1], 3, 3))
        out[..., 0, 1] = -xi[..., 2]
        out[..., 0, 2] = xi[..., 1]
        out[..., 1, 0] = xi[..., 2]
        out[..., 1, 2] = -xi[..., 0]
        return out

    @staticmethod
    def _v_coeffs(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return (sin w / w, (1 - cos w) / w), series near w = 0."""
        small = np.abs(w) < _SMALL
        ws = np.where(small, 1.0, w)
        a = np.where(small, 1.0 - w * w / 6.0, np.sin(ws) / ws)
        b = np.where(small, w / 2.0 - w ** 3 / 24.0, (1.0 - np.cos(ws)) / ws)
        return a, b

    def exp_matrix(self, xi: object) -> np.ndarray:
        xi = np.asarray(xi, dtype=float)
        w = xi[..., 2]
        a, b = self._v_coeffs(w)
        x = a * xi[..., 0] - b * xi[..., 1]
        y = b * xi[..., 0] + a * xi[..., 1]
        return self.matrix(np.stack([x, y, w], -1))

    def log(self, g: object) -> np.ndarray:
        q = self.coords(self._to_matrix(g))
        w = q[..., 2]
        a, b = self._v_coeffs(w)
        det = a * a + b * b
        v1 = (a * q[..., 0] + b * q[..., 1]) / det
        v2 = (-b * q[..., 0] + a * q[..., 1]) / det
        return np.stack([v1, v2, w], -1)

    def lifted_action(self, q: object) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        out = np.zeros((*q.shape[:-1], 3, 3))
        out[..., :2, :2] = np.swapaxes(_rot2(q[..., 2]), -1, -2)
        out[..., 2, 2] = 1.0
        return out

    def body_to_rates(self, q: object) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        out = np.zeros((*q.shape[:-1], 3, 3))
        out[..., :2, :2] = _rot2(q[..., 2])
        out[..., 2, 2] = 1.0
        return out


class _SO2(LieGroup):
    """The rotation group of the plane, coordinate (theta,)."""

    def matrix(self, q: object) -> np.ndarray:
        return _rot2(np.asarray(q, dtype=float)[..., 0])

    def coords(self, g: object) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        return np.arctan2(g[..., 1, 0], g[..., 0, 0])[..., None]

    def hat(self, xi: object) -> np.ndarray:
        xi = np.asarray(xi, dtype=float)
        out = np.zeros((*xi.shape[:-1], 2, 2))
        out[..., 0, 1] = -xi[..., 0]
        out[..., 1, 0] = xi[..., 0]
        return out

    def vee(self, X: object) -> np.ndarray:
        return np.asarray(X, dtype=float)[..., 1, 0][..., None]

    def ad(self, xi: object) -> np.ndarray:
        xi = np.asarray(xi, dtype=float)
        return np.zeros((*xi.shape[:-1], 1, 1))

    def exp_matrix(self, xi: object) -> np.ndarray:
        return self.matrix(xi)

    def log(self, g: object) -> np.ndarray:
        return self.coords(self._to_matrix(g))

    def lifted_action(self, q: object) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        return np.ones((*q.shape[:-1], 1, 1))

    def body_to_rates(self, q: object) -> np.ndarray:
        return self.lifted_action(q)


def _hat3(w: np.ndarray) -> np.ndarray:
    out = np.zeros((*w.shape[:-1], 3, 3))
    out[..., 0, 1] = -w[..., 2]
    out[..., 0, 2] = w[..., 1]
    out[..., 1, 0] = w[..., 2]
    out[..., 1, 2] = -w[..., 0]
    out[..., 2, 0] = -w[..., 1]
    out[..., 2, 1] = w[..., 0]
    return out


class _SO3(LieGroup):
    """The rotation group of space, coordinates (alpha, beta, gamma): Rz(g) Ry(b) Rx(a)."""

    def matrix(self, q: object) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        ca, sa = np.cos(q[..., 0]), np.sin(q[..., 0])
        cb, sb = np.cos(q[..., 1]), np.sin(q[..., 1])
        cg, sg = np.cos(q[..., 2]), np.sin(q[..., 2])
        rows = [
            [cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa],
            [sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa],
            [-sb, cb * sa, cb * ca],
        ]
        return np.stack([np.stack(r, -1) for r in rows], -2)

    def coords(self, g: object) -> np.ndarray:
        R = np.asarray(g, dtype=float)
        alpha = np.arctan2(R[..., 2, 1], R[..., 2, 2])
        beta = np.arctan2(-R[..., 2, 0], np.hypot(R[..., 2, 1], R[..., 2, 2]))
        gamma = np.arctan2(R[..., 1, 0], R[..., 0, 0])
        return np.stack([alpha, beta, gamma], -1)

    def hat(self, xi: object) -> np.ndarray:
        return _hat3(np.asarray(xi, dtype=float))

    def vee(self, X: object) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        return np.stack([X[..., 2, 1], X[..., 0, 2], X[..., 1, 0]], -1)

    def ad(self, xi: object) -> np.ndarray:
        return _hat3(np.asarray(xi, dtype=float))

    def exp_matrix(self, xi: object) -> np.ndarray:
        w = np.asarray(xi, dtype=float)
        th = np.linalg.norm(w, axis=-1)
        small = th < _SMALL
        ts = np.where(small, 1.0, th)
        a = np.where(small, 1.0 - th * th / 6.0, np.sin(ts) / ts)
        b = np.where(small, 0.5 - th * th / 24.0, (1.0 - np.cos(ts)) / (ts * ts))
        K = _hat3(w)
        eye = np.broadcast_to(np.eye(3), K.shape)
        return eye + a[..., None, None] * K + b[..., None, None] * (K @ K)

    def log(self, g: object) -> np.ndarray:
        R = self._to_matrix(g)
        v = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0],
                      R[..., 1, 0] - R[..., 0, 1]], -1)          # 2 sin(th) n
        cos_t = (np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0
        sin_t = np.linalg.norm(v, axis=-1) / 2.0
        th = np.arctan2(sin_t, cos_t)
        small = th < 1e-6
        scale = np.where(small, 0.5 + th * th / 12.0, th / (2.0 * np.where(small, 1.0, sin_t)))
        out = scale[..., None] * v
        near_pi = th > np.pi - 1e-3
        if np.any(near_pi):
            # Axis from the symmetric part: (R + R^T)/2 - cos(th) I = (1 - cos th) n n^T.
            B = (R + np.swapaxes(R, -1, -2)) / 2.0 - cos_t[..., None, None] * np.eye(3)
            k = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
            col = np.take_along_axis(B, k[..., None, None].repeat(3, -2), -1)[..., 0]
            n = col / np.linalg.norm(col, axis=-1, keepdims=True)
            s = np.sign(np.sum(n * v, axis=-1))
            n = n * np.where(s == 0, 1.0, s)[..., None]
            out = np.where(near_pi[..., None], th[..., None] * n, out)
        return out

    def lifted_action(self, q: object) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        ca, sa = np.cos(q[..., 0]), np.sin(q[..., 0])
        cb, sb = np.cos(q[..., 1]), np.sin(q[..., 1])
        zero, one = np.zeros_like(ca), np.ones_like(ca)
        rows = [[one, zero, -sb], [zero, ca, cb * sa], [zero, -sa, ca * cb]]
        return np.stack([np.stack(r, -1) for r in rows], -2)


SE2 = _SE2('SE(2)', 3, ('x', 'y', 'theta'), 3, (2,))
SO2 = _SO2('SO(2)', 1, ('theta',), 2, (0,))
SO3 = _SO3('SO(3)', 3, ('alpha', 'beta', 'gamma'), 3, (0, 2))

#: The fiber groups by name.
GROUPS: dict[str, LieGroup] = {grp.name: grp for grp in (SE2, SO2, SO3)}


def group_by_name(name: str) -> LieGroup:
    """
    Return the fiber group called ``name`` ('SE(2)', 'SO(2)' or 'SO(3)').

    :raises ModelError: for an unknown name (the message lists the known ones).
    """
    try:
        return GROUPS[name]
    except KeyError:
        raise ModelError(
            f'group {name!r} is not a known fiber group; known: {", ".join(GROUPS)}.'
        ) from None
