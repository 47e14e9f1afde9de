"""
Gait evaluation: geometric and dynamic phase, scaled momentum, gait classes (Chapter 6).

- :func:`geometric_phase_line`: I_GEO = closed-integral of -A(r) dr (eq. 6.2), by
  composite Gauss-Legendre quadrature in time over the smooth pieces of the gait.
- :func:`geometric_phase_area`: the same quantity from the height functions (eqs. 6.5-6.7,
  with the sign of errata 1): I_GEO = -iint w(r) F(r) dr1 dr2, w the counter-clockwise
  winding number of the gait, for any closed curve (self-crossing ones included). It uses
  only F, never A: for every abscissa r1 the crossings of the vertical line with the curve are
  found (on the x-monotone pieces of the curve), the winding number is piecewise constant
  between consecutive crossings, and F is integrated with Gauss-Legendre on each interval with
  w != 0 (so F is never evaluated outside the enclosed regions). The outer integral over r1 is
  split at the abscissae of the turning points and uses tanh-sinh (double exponential)
  quadrature, which converges fast despite the algebraic endpoint behaviour of the crossings
  at the turning points (a square root at an ordinary turning point, a higher root at a flat
  one such as the superellipse of erratum 8). For m = 3 it integrates the 2-form over the
  cone surface from the cycle mean to the curve.
- :func:`momentum_along`: rho(t) from rho_dot = r_dot^T Sigma r_dot, rho(0) = rho0
  (eq. 5.8); :func:`dynamic_phase`: I_DYN = integral of Gamma_bar rho dt (eq. 6.3).
- :func:`classify`: the gait classes of Sections 6.3-6.4 with stated tolerances.
"""

from __future__ import annotations

from dataclasses import dataclass
import itertools
import math
from typing import Any

import numpy as np

from gait_mechanics.errors import GaitError
from gait_mechanics.gaits.base import Gait

__all__ = [
    'KINEMATIC_RTOL',
    'PURELY_DYNAMIC_RTOL',
    'GaitEvaluation',
    'classify',
    'dynamic_phase',
    'evaluate_gait',
    'gauss_nodes',
    'geometric_phase_area',
    'geometric_phase_line',
    'momentum_along',
]

#: rho counts as identically zero when max|rho| <= KINEMATIC_RTOL * (1 + integral |rho_dot|).
KINEMATIC_RTOL = 1e-8
#: I_GEO counts as zero when |I_GEO| <= PURELY_DYNAMIC_RTOL * (1 + integral |A r_dot| dt).
PURELY_DYNAMIC_RTOL = 1e-8


def gauss_nodes(a: np.ndarray, b: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """
    Return Gauss-Legendre nodes and weights on each interval [a_i, b_i].

    :param a: interval starts, shape (P,).
    :param b: interval ends, shape (P,).
    :param order: points per interval.
    :returns: ``(nodes, weights)`` of shape (P, order).
    """
    x, w = np.polynomial.legendre.leggauss(order)
    a = np.asarray(a, dtype=float)[:, None]
    b = np.asarray(b, dtype=float)[:, None]
    half = 0.5 * (b - a)
    return a + half * (x + 1.0), half * w


def _panels(gait: Gait, cycles: int, per_piece: int) -> tuple[np.ndarray, np.ndarray]:
    """Split [0, cycles*period] at the gait's breakpoints into equal panels per piece."""
    breaks = gait.breakpoints(cycles)
    a, b = [], []
    for lo, hi in itertools.pairwise(breaks):
        edges = np.linspace(lo, hi, per_piece + 1)
        a.append(edges[:-1])
        b.append(edges[1:])
    return np.concatenate(a), np.concatenate(b)


def _panel_count(gait: Gait, cycles: int, per_cycle: int) -> int:
    pieces = max(1, len(gait.breakpoints(cycles)) - 1)
    return max(2, math.ceil(per_cycle * cycles / pieces))


def geometric_phase_line(model: Any, gait: Gait, *, cycles: int = 1, panels: int = 64,
                         order: int = 16) -> np.ndarray:
    """
    Return I_GEO = closed-integral of -A(r) dr over ``cycles`` cycles (eq. 6.2).

    :param model: a CompiledModel (uses ``A``).
    :param gait: the gait.
    :param cycles: number of cycles.
    :param panels: Gauss-Legendre panels per cycle (split at the breakpoints).
    :param order: points per panel.
    :returns: array of shape (l,).
    """
    a, b = _panels(gait, cycles, _panel_count(gait, cycles, panels))
    t, w = gauss_nodes(a, b, order)
    t, w = t.ravel(), w.ravel()
    r, rd = gait.r(t), gait.r_dot(t)
    A = np.asarray(model.A(r))
    integrand = -np.einsum('ijn,jn->in', A, rd)
    return integrand @ w


def _monotone_pieces(gait: Gait, samples: int = 400) -> list[tuple[float, float]]:
    """Return the t-intervals of one cycle on which r1(t) is strictly monotone."""
    from scipy.optimize import brentq

    breaks = gait.breakpoints(1)
    pieces: list[tuple[float, float]] = []
    for lo, hi in itertools.pairwise(breaks):
        ts = np.linspace(lo, hi, samples + 1)
        xd = gait.r_dot(ts)[0]
        scale = np.max(np.abs(xd))
        if scale < 1e-13:
            continue  # x constant on this piece (a vertical edge): no crossings
        cuts = [lo]
        sgn = np.sign(np.where(np.abs(xd) < 1e-14 * scale, 0.0, xd))
        nz = np.flatnonzero(sgn)
        for i, j in itertools.pairwise(nz):
            if sgn[i] != sgn[j]:
                cuts.append(float(brentq(lambda s: float(gait.r_dot(s)[0]), ts[i], ts[j],
                                         xtol=1e-15, rtol=1e-15)))
        cuts.append(hi)
        for c0, c1 in itertools.pairwise(cuts):
            if c1 - c0 > 1e-13:
                x0, x1 = gait.r(np.array([c0, c1]))[0]
                if abs(x1 - x0) > 1e-13:
                    pieces.append((c0, c1))
    return pieces


def _invert_x(gait: Gait, t0: float, t1: float, x: np.ndarray) -> np.ndarray:
    """Solve r1(t) = x for t in [t0, t1] (r1 monotone there), vectorised bisection+Newton."""
    x0, x1 = gait.r(np.array([t0, t1]))[0]
    inc = x1 > x0
    lo = np.full(x.shape, t0)
    hi = np.full(x.shape, t1)
    for _ in range(56):
        mid = 0.5 * (lo + hi)
        xm = gait.r(mid)[0]
        below = (xm < x) if inc else (xm > x)
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    t = 0.5 * (lo + hi)
    for _ in range(2):
        xd = gait.r_dot(t)[0]
        ok = np.abs(xd) > 1e-8
        step = np.where(ok, (gait.r(t)[0] - x) / np.where(ok, xd, 1.0), 0.0)
        t = np.clip(t - step, t0, t1)
    return t


def _tanh_sinh(levels: int) -> tuple[np.ndarray, np.ndarray]:
    """Return tanh-sinh nodes/weights on (-1, 1) with step 3/levels (|k h| <= 3.2)."""
    h = 3.0 / levels
    k = np.arange(-int(3.2 / h), int(3.2 / h) + 1)
    s = 0.5 * math.pi * np.sinh(k * h)
    x = np.tanh(s)
    w = h * 0.5 * math.pi * np.cosh(k * h) / np.cosh(s) ** 2
    keep = np.abs(x) < 1.0
    return x[keep], w[keep]


def _area_2d(model: Any, gait: Gait, order_x: int, order_y: int) -> np.ndarray:
    pieces = _monotone_pieces(gait)
    if not pieces:
        return np.zeros(int(model.l))
    ends = np.array([gait.r(np.array(p))[0] for p in pieces])  # (K, 2) x at piece ends
    xs = np.unique(np.round(ends.ravel(), 14))
    lo_x, hi_x = np.min(ends, axis=1), np.max(ends, axis=1)
    signs = np.sign(ends[:, 1] - ends[:, 0])
    u, wu = _tanh_sinh(order_x)
    gy, wy = np.polynomial.legendre.leggauss(order_y)
    total = np.zeros(int(model.l))
    for xa, xb in itertools.pairwise(xs):
        if xb - xa < 1e-13:
            continue
        xn = 0.5 * (xa + xb) + 0.5 * (xb - xa) * u
        wx = 0.5 * (xb - xa) * wu
        mid = 0.5 * (xa + xb)
        active = [k for k in range(len(pieces)) if lo_x[k] < mid < hi_x[k]]
        if len(active) < 2:
            continue
        ys = np.empty((len(active), xn.size))
        sg = np.empty(len(active))
        for j, k in enumerate(active):
            tk = _invert_x(gait, pieces[k][0], pieces[k][1], xn)
            ys[j] = gait.r(tk)[1]
            sg[j] = signs[k]
        order = np.argsort(ys, axis=0)
        ys_sorted = np.take_along_axis(ys, order, axis=0)
        # Winding number just above the j-th sorted crossing: ccw w at a point is the sum of
        # -sign(dx) over the crossings above it, i.e. cumulative from the top.
        contrib = -sg[order]
        above = np.cumsum(contrib[::-1], axis=0)[::-1]  # sum over crossings >= j
        w_int = above[1:]  # winding on the interval (y_j, y_{j+1}): crossings above y_{j+1}
        ya, yb = ys_sorted[:-1], ys_sorted[1:]
        half = 0.5 * (yb - ya)
        yq = ya[..., None] + half[..., None] * (gy + 1.0)
        xq = np.broadcast_to(xn[None, :, None], yq.shape)
        keep = (w_int != 0) & (half > 0)
        if not np.any(keep):
            continue
        F = np.asarray(model.height(np.stack([xq[keep], yq[keep]])))  # (l, K, order_y)
        inner = np.einsum('lkq,q->lk', F, wy) * (half[keep] * w_int[keep])
        col = np.nonzero(keep)[1]
        per_x = np.zeros((F.shape[0], xn.size))
        np.add.at(per_x.T, col, inner.T)
        total += per_x @ wx
    return -total


def _area_cone(model: Any, gait: Gait, order: int) -> np.ndarray:
    """Integrate the height 2-form over the cone from the cycle mean (m = 3)."""
    n_t = 512
    t = np.linspace(0.0, float(gait.period), n_t, endpoint=False)
    wt = float(gait.period) / n_t
    r, rd = gait.r(t), gait.r_dot(t)
    c = np.mean(r, axis=1)
    s, ws = np.polynomial.legendre.leggauss(order)
    s, ws = 0.5 * (s + 1.0), 0.5 * ws
    d = r - c[:, None]                                  # dS/ds
    pts = c[:, None, None] + s[None, :, None] * d[:, None, :]   # (3, S, T)
    dSt = s[None, :, None] * rd[:, None, :]            # dS/dt
    F = np.asarray(model.height(pts.reshape(3, -1))).reshape(-1, 3, order, n_t)
    pairs = ((0, 1), (0, 2), (1, 2))
    total = np.zeros(F.shape[0])
    for p, (j, k) in enumerate(pairs):
        jac = d[j][None, :] * dSt[k] - d[k][None, :] * dSt[j]
        total += np.einsum('lst,st,s->l', F[:, p], jac, ws) * wt
    return -total


def geometric_phase_area(model: Any, gait: Gait, *, order_x: int = 48,
                         order_y: int = 24) -> np.ndarray:
    """
    Return I_GEO of one cycle from the height functions (eqs. 6.5-6.7, errata 1 sign).

    :param model: a CompiledModel (uses ``height``; for m = 3 the pair components).
    :param gait: a closed gait.
    :param order_x: Gauss-Legendre points per abscissa interval (m = 2) or along the cone
        generators (m = 3).
    :param order_y: Gauss-Legendre points per winding interval (m = 2).
    :returns: array of shape (l,).
    :raises GaitError: for a base dimension other than 1, 2, 3 or an open gait.
    """
    gait.check_closed()
    m = gait.base_dim
    if m == 1:
        return np.zeros(int(model.l))
    if m == 2:
        return _area_2d(model, gait, order_x, order_y)
    if m == 3:
        return _area_cone(model, gait, order_x)
    raise GaitError(f'area integral needs a base of dimension 1-3, got {m}.')


def momentum_along(model: Any, gait: Gait, t: np.ndarray, *, rho0: float | np.ndarray = 0.0,
                   order: int = 10) -> np.ndarray | None:
    """
    Return rho(t) at sorted times t >= 0 from rho_dot = r_dot^T Sigma r_dot (eq. 5.8).

    :param model: a CompiledModel (uses ``Sigma``).
    :param gait: the gait.
    :param t: sorted sample times starting at or after 0.
    :param rho0: rho(0).
    :param order: unused (kept for compatibility): rho comes from
        :func:`gait_mechanics.momentum_path.rho_on_steps` (6-point rules per interval; the
        samples must include the breakpoints for full accuracy).
    :returns: array (l-k, N), or None for a system without momentum.
    """
    if not getattr(model, 'has_momentum', False):
        return None
    from gait_mechanics.momentum_path import rho_on_steps

    t = np.asarray(t, dtype=float)
    end = float(t[-1])
    cycles = max(1, math.ceil(end / float(gait.period) - 1e-12))
    fine = np.arange(0.0, end, float(gait.period) / 512)
    brk = gait.breakpoints(cycles)
    grid = np.unique(np.concatenate([[0.0], fine, brk[brk <= end], t]))
    p = int(model.l - model.k)
    start = np.broadcast_to(np.asarray(rho0, dtype=float).ravel(), (p,)).copy()
    rho, _, _ = rho_on_steps(model, gait.r, gait.r_dot, grid, np.zeros(0), start)
    return rho[:, np.searchsorted(grid, t)]


def dynamic_phase(model: Any, gait: Gait, *, cycles: int = 1, panels: int = 64,
                  order: int = 16, rho0: float | np.ndarray = 0.0) -> np.ndarray:
    """
    Return I_DYN = integral of Gamma_bar(r) rho dt over ``cycles`` cycles (eq. 6.3).

    :returns: array (l,) (zeros for a system without momentum).
    """
    if not getattr(model, 'has_momentum', False):
        return np.zeros(int(model.l))
    a, b = _panels(gait, cycles, _panel_count(gait, cycles, panels))
    t, w = gauss_nodes(a, b, order)
    t, w = t.ravel(), w.ravel()
    rho = momentum_along(model, gait, t, rho0=rho0)
    G = np.asarray(model.Gamma_bar(gait.r(t)))
    return np.einsum('ipn,pn,n->i', G, rho, w)


def classify(rho_max: float, rho_activity: float, i_geo: np.ndarray, geo_activity: float,
             has_momentum: bool) -> str:
    """
    Return the gait class of Sections 6.3-6.4.

    ``'kinematic'`` when the system has no momentum or rho stays zero
    (max|rho| <= KINEMATIC_RTOL (1 + integral |rho_dot|)); else ``'purely_dynamic'`` when
    |I_GEO| <= PURELY_DYNAMIC_RTOL (1 + integral |A r_dot|); else ``'kinodynamic'``.
    """
    if not has_momentum or rho_max <= KINEMATIC_RTOL * (1.0 + rho_activity):
        return 'kinematic'
    if float(np.max(np.abs(i_geo))) <= PURELY_DYNAMIC_RTOL * (1.0 + geo_activity):
        return 'purely_dynamic'
    return 'kinodynamic'


@dataclass(frozen=True)
class GaitEvaluation:
    """
    The Chapter-6 quantities of one gait over some cycles (body coordinates).

    :param I_geo: geometric phase (l,).
    :param I_dyn: dynamic phase (l,).
    :param zeta: I_geo + I_dyn (l,).
    :param rho_final: rho at the end, or None.
    :param rho_max: max |rho| along the run (0 without momentum).
    :param gait_type: 'kinematic', 'purely_dynamic' or 'kinodynamic'.
    """

    I_geo: np.ndarray
    I_dyn: np.ndarray
    zeta: np.ndarray
    rho_final: np.ndarray | None
    rho_max: float
    gait_type: str


def evaluate_gait(model: Any, gait: Gait, *, cycles: int = 1) -> GaitEvaluation:
    """
    Return I_GEO (line integral), I_DYN, zeta, rho and the class of ``gait``.

    :param model: a CompiledModel.
    :param gait: the gait.
    :param cycles: number of cycles.
    """
    i_geo = geometric_phase_line(model, gait, cycles=cycles)
    i_dyn = dynamic_phase(model, gait, cycles=cycles)
    a, b = _panels(gait, cycles, _panel_count(gait, cycles, 64))
    t, w = gauss_nodes(a, b, 8)
    t, w = t.ravel(), w.ravel()
    r, rd = gait.r(t), gait.r_dot(t)
    geo_activity = float(np.sum(np.abs(np.einsum('ijn,jn->in', np.asarray(model.A(r)), rd))
                                .max(axis=0) * w))
    rho_final = None
    rho_max = 0.0
    rho_activity = 0.0
    if getattr(model, 'has_momentum', False):
        rho = momentum_along(model, gait, np.sort(np.concatenate([t, gait.breakpoints(cycles)])))
        rho_final = rho[:, -1]
        rho_max = float(np.max(np.abs(rho)))
        S = np.asarray(model.Sigma(r))
        rate = np.einsum('pijn,in,jn->pn', S, rd, rd)
        rho_activity = float(np.sum(np.abs(rate).max(axis=0) * w))
    kind = classify(rho_max, rho_activity, i_geo, geo_activity,
                    bool(getattr(model, 'has_momentum', False)))
    return GaitEvaluation(i_geo, i_dyn, i_geo + i_dyn, rho_final, rho_max, kind)
