"""
The scaled momentum along a prescribed shape path (eqs. 5.4, 5.7-5.9), on an integrator grid.

With rho = f p and the exact momentum equation (design/reduction.md step 6)
``p_dot = r_dot^T sigma_rr r_dot + (sigma_rp . r_dot) p`` (sigma_pp = 0), rho obeys::

    rho_dot = r_dot^T Sigma r_dot + (c(r) . r_dot) rho,    c = sigma_rp + grad(f)/f.

When f is an integrating factor (d ln f = -sigma_rp, eq. 5.7) c vanishes and rho is a plain
quadrature of r_dot^T Sigma r_dot (the fast path: 6-point Gauss-Legendre on every
sub-interval). When it is not (no exact integrating factor exists, e.g. the VI snakeboard with
a massive middle link, where curl(sigma_rp) != 0) the residual term is kept and the linear ODE
is solved by 6-stage Gauss collocation on every step (order 12 at the step ends, stage order 7
inside), so the reduced route stays exact. c is the model's exact
:meth:`~gait_mechanics.model.CompiledModel.momentum_residual` (built from the regular momentum
row, finite where only Omega's normalisation is singular).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from typing import Any

import numpy as np


__all__ = ['RESIDUAL_TOL', 'rho_on_steps']

#: c counts as zero (f is an integrating factor) when max|c| <= RESIDUAL_TOL along the path.
RESIDUAL_TOL = 1e-7


#: Nodes of the 6-stage Gauss collocation on [0, 1] (Gauss-Legendre points).
_GAUSS6 = 0.5 * (np.polynomial.legendre.leggauss(6)[0] + 1.0)


@lru_cache(maxsize=4)
def _collocation(s: int, theta: tuple[float, ...]) -> tuple[np.ndarray, ...]:
    """Gauss collocation: nodes c, matrix A, weights b, and W (rows: integrals to theta)."""
    x, _ = np.polynomial.legendre.leggauss(s)
    c = 0.5 * (x + 1.0)
    A = np.empty((s, s))
    b = np.empty(s)
    W = np.empty((len(theta), s))
    for j in range(s):
        others = np.delete(c, j)
        poly = np.polynomial.Polynomial.fromroots(others) / np.prod(c[j] - others)
        integ = poly.integ()
        A[:, j] = integ(c) - integ(0.0)
        b[j] = integ(1.0) - integ(0.0)
        W[:, j] = integ(np.asarray(theta)) - integ(0.0)
    return c, A, b, W


def rho_on_steps(model: Any, r_fn: Callable[[np.ndarray], np.ndarray],
                 rd_fn: Callable[[np.ndarray], np.ndarray], edges: np.ndarray,
                 frac: np.ndarray, rho0: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray]:
    """
    Return rho at the step edges, at edges[n] + frac*h_n, and the per-step integral of |rho_dot|.

    :param model: a CompiledModel with momentum.
    :param r_fn: shape path, t (N,) -> (m, N).
    :param rd_fn: its time derivative.
    :param edges: step edges (N+1,).
    :param frac: fractions of a step where rho is wanted.
    :param rho0: rho at edges[0], shape (p,).
    :returns: arrays of shape (p, N+1), (p, N, len(frac)), (N,).
    """
    if model.integrating_factor_exact is not False:
        return _quadrature(model, r_fn, rd_fn, edges, frac, rho0)
    # Does the residual term matter along this path?  c at the collocation nodes decides,
    # and the collocation reuses it.
    a, h = edges[:-1], np.diff(edges)
    t = (a[:, None] + h[:, None] * _GAUSS6[None, :]).ravel()
    r = r_fn(t)
    coef = model.momentum_residual(r, on_singular='nan')
    finite = None if coef is None else np.abs(coef[np.isfinite(coef)])
    if finite is None or finite.size == 0 or float(np.max(finite)) <= RESIDUAL_TOL:
        return _quadrature(model, r_fn, rd_fn, edges, frac, rho0)
    if not np.all(np.isfinite(coef)):  # the model's own handling of singular shapes
        coef = model.momentum_residual(r)
    return _collocated(model, r, rd_fn(t), coef, h, frac, rho0)


def _quadrature(model: Any, r_fn: Any, rd_fn: Any, edges: np.ndarray, frac: np.ndarray,
                rho0: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a, h = edges[:-1], np.diff(edges)
    ends = np.concatenate([[1.0], frac])
    starts = np.repeat(a, ends.size)
    stops = (a[:, None] + h[:, None] * ends[None, :]).ravel()
    x, w = np.polynomial.legendre.leggauss(6)
    half = 0.5 * (stops - starts)[:, None]
    nodes = starts[:, None] + half * (x + 1.0)
    weights = half * w
    flat = nodes.ravel()
    rd = rd_fn(flat)
    S = np.asarray(model.Sigma(r_fn(flat)))
    rate = np.einsum('pijn,in,jn->pn', S, rd, rd)
    p = rate.shape[0]
    rate = rate.reshape(p, *nodes.shape)
    seg = (rate * weights).sum(axis=2).reshape(p, a.size, ends.size)
    act = (np.max(np.abs(rate), axis=0) * weights).sum(axis=1).reshape(a.size, ends.size)[:, 0]
    at_edges = np.concatenate([np.zeros((p, 1)), np.cumsum(seg[:, :, 0], axis=1)], axis=1)
    at_edges += rho0[:, None]
    inner = at_edges[:, :-1, None] + seg[:, :, 1:]
    return at_edges, inner, act


def _collocated(model: Any, r: np.ndarray, rd: np.ndarray, coef: np.ndarray, h: np.ndarray,
                frac: np.ndarray,
                rho0: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss collocation on steps ``h`` from r, r_dot and c at their :data:`_GAUSS6` nodes."""
    s = _GAUSS6.size
    _, A, b, W = _collocation(s, tuple(float(v) for v in frac))
    S = np.asarray(model.Sigma(r))
    src = np.einsum('pijn,in,jn->pn', S, rd, rd)            # r_dot^T Sigma r_dot
    beta = np.einsum('pin,in->pn', coef, rd)                 # c . r_dot
    if not np.all(np.isfinite(beta)):
        from gait_mechanics.errors import GaitError
        raise GaitError(f'{model.system_id}: the momentum residual is not finite on the path.')
    p = src.shape[0]
    if p != 1:
        from gait_mechanics.errors import GaitError
        raise GaitError('the residual momentum term is implemented for one momentum only.')
    n = h.size
    src = src[0].reshape(n, s)
    beta = beta[0].reshape(n, s)
    # Stage equations: Y = rho_n 1 + h A (src + beta Y)  =>  (I - h A diag(beta)) Y = ...
    M = np.eye(s)[None] - h[:, None, None] * A[None] * beta[:, None, :]
    rhs = np.stack([np.ones((n, s)), h[:, None] * (src @ A.T)], axis=-1)   # (n, s, 2)
    sol = np.linalg.solve(M, rhs)                            # Y = P rho_n + Q
    P, Q = sol[..., 0], sol[..., 1]
    gain = 1.0 + h * np.einsum('j,nj->n', b, beta * P)
    shift = h * np.einsum('j,nj->n', b, src + beta * Q)
    rho = np.empty(n + 1)
    rho[0] = float(rho0[0])
    for k in range(n):
        rho[k + 1] = gain[k] * rho[k] + shift[k]
    Y = P * rho[:-1, None] + Q
    f = src + beta * Y                                       # rho_dot at the stages
    inner = rho[:-1, None] + h[:, None] * (f @ W.T)
    act = h * np.einsum('j,nj->n', b, np.abs(f))
    return rho[None], inner[None], act
