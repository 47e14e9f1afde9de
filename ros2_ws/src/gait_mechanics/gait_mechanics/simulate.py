"""
Net motion of a gait: reduced (Lie-group integrator) and full (Lagrange-d'Alembert) routes.

``reduced``: the reconstruction equation xi = -A(r) r_dot + Gamma_bar(r) rho with
rho_dot = r_dot^T Sigma(r) r_dot (eqs. 5.7-5.9), rho(0) = 0 (start at rest). rho is a
quadrature along the prescribed shape (Gauss-Legendre, 8 points per sub-interval), and
g_dot = T_e L_g xi is integrated on the group with the sixth-order Magnus method of Blanes,
Casas and Ros (three Gauss nodes, two nested commutators), steps aligned with the gait's
breakpoints. Error control by step doubling: the run is repeated with half the steps, the
difference estimates the error (order 6: err ~ diff/63), and the step count is doubled until
the estimate is below ``tol``.

``full``: :mod:`gait_mechanics.full_dynamics` (inertial coordinates, no reduction),
integrated with scipy's DOP853 at rtol = atol = 1e-12 on each smooth piece of the gait.

Both start at g = e. Before integrating, the gait is checked against the singular set of the
model; a gait that reaches it is rejected with the time and shape where it does.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
import itertools
import math
from typing import Any

import numpy as np

from gait_mechanics.errors import GaitError
from gait_mechanics.evaluation import classify
from gait_mechanics.gaits.base import check_period, Gait

__all__ = [
    'MAX_CYCLES',
    'Prediction',
    'SimulationResult',
    'check_singular',
    'magnus6_steps',
    'momentum_from_velocity',
    'predict_motion',
    'simulate',
]

#: Largest number of cycles a simulation accepts.
MAX_CYCLES = 1000
_SQ15 = math.sqrt(15.0)
_C3 = np.array([0.5 - _SQ15 / 10.0, 0.5, 0.5 + _SQ15 / 10.0])


@dataclass(frozen=True)
class SimulationResult:
    """
    The outcome of :func:`simulate` (body coordinates for zeta, I_geo, I_dyn).

    :param system: system id.
    :param gait: gait name.
    :param cycles: number of cycles.
    :param method: 'reduced' or 'full'.
    :param fiber_coordinates: names of the group coordinates.
    :param net: group coordinates after all cycles, shape (l,).
    :param net_matrix: the group element as a matrix.
    :param per_cycle: coordinates after each cycle, shape (cycles, l).
    :param zeta: integral of xi over the run, shape (l,).
    :param I_geo: geometric phase over the run (line integral), shape (l,).
    :param I_dyn: dynamic phase over the run, shape (l,).
    :param rho_final: rho at the end, or None for a system without momentum.
    :param gait_type: 'kinematic', 'purely_dynamic' or 'kinodynamic'.
    :param min_singular_distance: min |singular_value| along the gait (None if the model
        has no singular set).
    :param t: sample times, shape (N,).
    :param r: shapes at the samples, shape (m, N).
    :param g: group coordinates at the samples (angles unwrapped), shape (N, l).
    :param rho: rho at the samples, shape (l-k, N), or None.
    :param error_estimate: integrator error estimate of ``net`` (reduced) or the tolerance.
    :param g_dot: fiber coordinate rates at the samples (full route only), shape (N, l).
    """

    system: str
    gait: str
    cycles: int
    method: str
    fiber_coordinates: tuple[str, ...]
    net: np.ndarray
    net_matrix: np.ndarray
    per_cycle: np.ndarray
    zeta: np.ndarray
    I_geo: np.ndarray
    I_dyn: np.ndarray
    rho_final: np.ndarray | None
    gait_type: str
    min_singular_distance: float | None
    t: np.ndarray = field(repr=False)
    r: np.ndarray = field(repr=False)
    g: np.ndarray = field(repr=False)
    rho: np.ndarray | None = field(repr=False, default=None)
    error_estimate: float = 0.0
    g_dot: np.ndarray | None = field(repr=False, default=None)

    def to_json(self) -> dict[str, Any]:
        """Return the JSON object of ``gaitplan simulate --json`` (keys of issue 4)."""
        rho = None
        if self.rho_final is not None:
            vals = [float(v) for v in np.ravel(self.rho_final)]
            rho = vals[0] if len(vals) == 1 else vals
        return {
            'system': self.system,
            'gait': self.gait,
            'cycles': self.cycles,
            'method': self.method,
            'fiber_coordinates': list(self.fiber_coordinates),
            'net': [float(v) for v in self.net],
            'net_matrix': np.asarray(self.net_matrix, dtype=float).tolist(),
            'per_cycle': np.asarray(self.per_cycle, dtype=float).tolist(),
            'zeta': [float(v) for v in self.zeta],
            'I_geo': [float(v) for v in self.I_geo],
            'I_dyn': [float(v) for v in self.I_dyn],
            'rho_final': rho,
            'gait_type': self.gait_type,
            'min_singular_distance': self.min_singular_distance,
        }


def _check_cycles(cycles: object) -> int:
    if isinstance(cycles, bool) or not isinstance(cycles, (int, np.integer)):
        raise GaitError(f'cycles must be an integer, got {cycles!r}.')
    n = int(cycles)
    if n < 1 or n > MAX_CYCLES:
        raise GaitError(f'cycles must be between 1 and {MAX_CYCLES}, got {n}.')
    return n


def check_singular(model: Any, gait: Gait, cycles: int = 1,
                   samples: int = 2000) -> float | None:
    """
    Reject a gait that reaches the model's singular set; return the closest approach.

    :param model: a CompiledModel (``singular_value``, ``is_singular``).
    :param gait: the gait.
    :param cycles: number of cycles (one is enough for a closed gait).
    :param samples: samples per cycle (plus the breakpoints).
    :returns: min |singular_value| along the gait, or None if the model has none.
    :raises GaitError: with the time and shape of the first singular sample or crossing.
    """
    sv_fn = getattr(model, 'singular_value', None)
    if sv_fn is None:
        return None
    t = np.unique(np.concatenate([np.linspace(0.0, float(gait.period), samples + 1),
                                  gait.breakpoints(1)]))
    r = gait.r(t)
    sv = np.asarray(sv_fn(r), dtype=float)
    if sv.ndim == 0:
        sv = np.full(t.shape, float(sv))
    sing = np.asarray(model.is_singular(r), dtype=bool) | ~np.isfinite(sv)
    hit = None
    if np.any(sing):
        hit = int(np.flatnonzero(sing)[0])
        t_hit = float(t[hit])
    else:
        cross = np.flatnonzero(np.sign(sv[:-1]) * np.sign(sv[1:]) < 0)
        if cross.size:
            lo, hi = float(t[cross[0]]), float(t[cross[0] + 1])
            s_lo = np.sign(sv[cross[0]])
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if np.sign(float(np.asarray(sv_fn(gait.r(np.array([mid]))))[0])) == s_lo:
                    lo = mid
                else:
                    hi = mid
            t_hit = 0.5 * (lo + hi)
            hit = -1
    if hit is not None:
        r_hit = gait.r(np.array([t_hit]))[:, 0]
        raise GaitError(
            f'gait {gait.name!r} reaches the singular set of {model.system_id} at '
            f't = {t_hit:.6g} s, r = {np.round(r_hit, 6).tolist()}.')
    return float(np.min(np.abs(sv)))


def _magnus6_left(group: Any, A1: np.ndarray, A2: np.ndarray, A3: np.ndarray,
                  h: np.ndarray) -> np.ndarray:
    """Sixth-order Magnus exponent for Y' = A(t) Y from the three Gauss-node values."""
    def br(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.einsum('nij,nj->ni', group.ad(x), y)

    hh = h[:, None]
    a1 = hh * A2
    a2 = (_SQ15 / 3.0) * hh * (A3 - A1)
    a3 = (10.0 / 3.0) * hh * (A3 - 2.0 * A2 + A1)
    c1 = br(a1, a2)
    c2 = -(1.0 / 60.0) * br(a1, 2.0 * a3 + c1)
    return a1 + a3 / 12.0 + (1.0 / 240.0) * br(-20.0 * a1 - a3 + c1, a2 + c2)


def magnus6_steps(group: Any, xi: np.ndarray, h: np.ndarray) -> np.ndarray:
    """
    Return the step exponents Omega_n with g_{n+1} = g_n exp(Omega_n) for g_dot = g xi.

    :param group: a LieGroup.
    :param xi: body velocities at the three Gauss nodes of each step, shape (N, 3, l).
    :param h: step lengths (N,).
    :returns: array (N, l).
    """
    # g_dot = g xi is H_dot = (-xi) H for H = g^{-1}: the left form with A = -xi.
    return -_magnus6_left(group, -xi[:, 0], -xi[:, 1], -xi[:, 2], np.asarray(h, float))


def _steps(gait: Gait, cycles: int, per_cycle: int) -> np.ndarray:
    breaks = gait.breakpoints(cycles)
    total = float(breaks[-1])
    edges = [np.array([0.0])]
    for lo, hi in itertools.pairwise(breaks):
        n = max(2, math.ceil(per_cycle * cycles * (hi - lo) / total))
        edges.append(np.linspace(lo, hi, n + 1)[1:])
    return np.concatenate(edges)


def _rho_at(model: Any, gait: Gait, edges: np.ndarray, frac: np.ndarray,
            rho0: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return rho at the edges, inside the steps and |rho_dot| per step (momentum_path)."""
    from gait_mechanics.momentum_path import rho_on_steps
    return rho_on_steps(model, gait.r, gait.r_dot, edges, frac, rho0)


_W3 = np.array([5.0, 8.0, 5.0]) / 18.0


def _reduced_run(model: Any, gait: Gait, edges: np.ndarray, rho0: np.ndarray,
                 g0: np.ndarray) -> dict[str, Any]:
    group = model.group
    a, h = edges[:-1], np.diff(edges)
    tn = (a[:, None] + h[:, None] * _C3[None, :]).ravel()
    r, rd = gait.r(tn), gait.r_dot(tn)
    xi_geo = -np.einsum('ijn,jn->in', np.asarray(model.A(r)), rd)
    xi = xi_geo
    rho_edges = None
    act = np.zeros(a.size)
    xi_dyn = np.zeros_like(xi_geo)
    if model.has_momentum:
        rho_edges, rho_in, act = _rho_at(model, gait, edges, _C3, rho0)
        G = np.asarray(model.Gamma_bar(r))
        xi_dyn = np.einsum('ipn,pn->in', G, rho_in.reshape(rho_in.shape[0], -1))
        xi = xi_geo + xi_dyn
    xi3 = xi.T.reshape(a.size, 3, -1)
    omega = magnus6_steps(group, xi3, h)
    steps = group.exp_matrix(omega)
    mats = np.empty((a.size + 1, *steps.shape[1:]))
    mats[0] = group.matrix(g0)
    for n in range(a.size):
        mats[n + 1] = mats[n] @ steps[n]
    coords = group.coords(mats)
    if group.angle_indices:
        idx = list(group.angle_indices)
        coords[:, idx] = np.unwrap(coords[:, idx], axis=0)

    def quad(v: np.ndarray) -> np.ndarray:
        return np.einsum('nci,c,n->ni', v.T.reshape(a.size, 3, -1), _W3, h)

    geo_steps = quad(xi_geo)
    geo_act = np.einsum('nc,c,n->n', np.max(np.abs(xi_geo), axis=0).reshape(a.size, 3), _W3,
                        h)
    return {'coords': coords, 'mats': mats, 'rho': rho_edges, 'zeta': quad(xi).sum(axis=0),
            'I_geo': geo_steps.sum(axis=0), 'I_dyn': quad(xi_dyn).sum(axis=0),
            'geo_act': geo_act, 'rho_act': act}


def _reduced(model: Any, gait: Gait, cycles: int, tol: float, rho0: np.ndarray,
             start: int = 128) -> tuple[np.ndarray, dict[str, Any], float]:
    g0 = model.group.identity()
    per = start
    coarse = _reduced_run(model, gait, _steps(gait, cycles, per // 2), rho0, g0)
    while True:
        edges = _steps(gait, cycles, per)
        fine = _reduced_run(model, gait, edges, rho0, g0)
        err = float(np.max(np.abs(fine['coords'][-1] - coarse['coords'][-1]))) / 63.0
        if err <= tol or per >= 65536:
            return edges, fine, err
        coarse, per = fine, per * 2


@lru_cache(maxsize=32)
def _full_dynamics(system_id: str, params: tuple[tuple[str, float], ...]) -> Any:
    from gait_mechanics.catalog import get_description
    from gait_mechanics.full_dynamics import build_full_dynamics
    return build_full_dynamics(get_description(system_id), dict(params))


#: ``progress(stage, fraction)`` of :func:`simulate`: a stage name and the fraction of it done
#: (None when unknown).
Progress = Callable[[str, float | None], None]


def _full(model: Any, gait: Gait, cycles: int, samples: np.ndarray,
          rtol: float = 1e-12, progress: Progress | None = None
          ) -> tuple[np.ndarray, np.ndarray]:
    """Integrate the full dynamics; return (g at samples (N, nl), zeta (nl,))."""
    from scipy.integrate import solve_ivp

    dyn = _full_dynamics(model.system_id, tuple(sorted(model.parameters.items())))
    group = model.group
    nl = dyn.nl
    breaks = gait.breakpoints(cycles)
    r0, rd0 = gait.r(0.0), gait.r_dot(0.0)
    q0 = np.concatenate([np.zeros(nl), r0])
    y = np.concatenate([np.zeros(nl), dyn.initial_fiber_velocity(q0, rd0), np.zeros(nl)])

    def rhs(t: float, yy: np.ndarray) -> np.ndarray:
        r, rd, rdd = gait.state(t)
        g, gd = yy[:nl], yy[nl:2 * nl]
        q = np.concatenate([g, r])
        qd = np.concatenate([gd, rd])
        gdd = dyn.fiber_acceleration(q, qd, rdd)
        xi = group.lifted_action(g) @ gd
        return np.concatenate([gd, gdd, xi])

    out = np.empty((samples.size, 2 * nl))
    for k, (lo, hi) in enumerate(itertools.pairwise(breaks)):
        if progress is not None:
            progress('full dynamics', k / (breaks.size - 1))
        sel = (samples >= lo) & (samples <= hi)
        sol = solve_ivp(rhs, (lo, hi), y, method='DOP853', rtol=rtol, atol=rtol,
                        dense_output=True)
        if not sol.success:
            raise GaitError(f'full simulation of {gait.name!r} failed at t = {sol.t[-1]:.6g}: '
                            f'{sol.message}')
        if np.any(sel):
            out[sel] = sol.sol(samples[sel])[:2 * nl].T
        y = sol.y[:, -1]
    return out[:, :nl], out[:, nl:], y[2 * nl:]


def _sample_times(gait: Gait, cycles: int, per_cycle: int = 200) -> np.ndarray:
    t = np.linspace(0.0, cycles * float(gait.period), per_cycle * cycles + 1)
    return np.unique(np.concatenate([t, gait.breakpoints(cycles)]))


def simulate(model: Any, gait: Gait, cycles: int = 1, method: str = 'reduced',
             period: float | None = None, *, tol: float = 1e-11,
             progress: Progress | None = None) -> SimulationResult:
    """
    Simulate ``cycles`` cycles of ``gait`` from g = e at rest; return the net motion.

    :param model: a CompiledModel.
    :param gait: a closed gait with one value per base variable of the model.
    :param cycles: number of cycles, 1..MAX_CYCLES.
    :param method: 'reduced' (Lie-group integrator) or 'full' (Lagrange-d'Alembert).
    :param period: seconds per cycle (overrides the gait's period).
    :param tol: error target of the reduced integrator (group coordinates).
    :param progress: called as the work goes on (see :data:`Progress`), e.g. by
        ``gaitplan simulate`` to show how far a long run is.
    :returns: a :class:`SimulationResult`.
    :raises GaitError: on bad arguments, an open gait or a gait reaching the singular set.
    """
    n = _check_cycles(cycles)
    if method not in ('reduced', 'full'):
        raise GaitError(f"method must be 'reduced' or 'full', got {method!r}.")
    if period is not None:
        gait = gait.with_(period=check_period(period))
    if method == 'full' and model.system_type == 'viscous':
        raise GaitError(f"{model.system_id} is viscous (inertia-free): it has no full "
                        "Lagrangian dynamics; use method='reduced'.")
    if gait.base_dim != int(model.m):
        raise GaitError(f'gait {gait.name!r} has {gait.base_dim} base variables but '
                        f'{model.system_id} has {model.m} ({", ".join(model.base_coordinates)}).')
    gait.check_closed()
    dist = check_singular(model, gait)
    group = model.group
    p = int(model.l - model.k) if model.has_momentum else 0
    rho0 = np.zeros(p)
    if progress is not None:
        progress('reduced integration', None)
    edges, run, err = _reduced(model, gait, n, tol, rho0)
    # I_GEO and I_DYN by the sixth-order Gauss quadrature on the integrator's nodes (the
    # independent quadratures of gait_mechanics.evaluation agree to 1e-8, see the tests).
    i_geo, i_dyn = run['I_geo'], run['I_dyn']
    samples = _sample_times(gait, n)
    rho_final = None if run['rho'] is None else run['rho'][:, -1]
    # Classification over one cycle (Sections 6.3-6.4).
    first = int(np.searchsorted(edges, float(gait.period) + 1e-12))
    geo_act = float(np.sum(run['geo_act'])) / n
    rho_max, rho_act = 0.0, 0.0
    if run['rho'] is not None:
        rho_max = float(np.max(np.abs(run['rho'][:, :first])))
        rho_act = float(np.sum(run['rho_act'][:first - 1]))
    kind = classify(rho_max, rho_act, i_geo / n, geo_act, bool(model.has_momentum))
    gd_s = None
    if method == 'reduced':
        idx = np.searchsorted(edges, samples)
        idx = np.clip(idx, 0, edges.size - 1)
        g_s = run['coords'][idx]
        t_s = edges[idx]
        ends = np.searchsorted(edges, np.arange(1, n + 1) * float(gait.period) - 1e-9)
        per_cycle = run['coords'][np.clip(ends, 0, edges.size - 1)]
        net = run['coords'][-1]
        zeta = run['zeta']
        rho_s = None if run['rho'] is None else run['rho'][:, idx]
    else:
        t_s = samples
        ends_t = np.arange(1, n + 1) * float(gait.period)
        all_t = np.unique(np.concatenate([samples, ends_t]))
        g_all, gd_all, zeta = _full(model, gait, n, all_t, progress=progress)
        g_s = g_all[np.searchsorted(all_t, samples)]
        gd_s = gd_all[np.searchsorted(all_t, samples)]
        per_cycle = g_all[np.searchsorted(all_t, ends_t)]
        net = per_cycle[-1]
        err = 1e-12
        rho_s = None
        if run['rho'] is not None:
            idx = np.clip(np.searchsorted(edges, samples), 0, edges.size - 1)
            rho_s = run['rho'][:, idx]
    if progress is not None:
        progress(f'{method} simulation', 1.0)
    return SimulationResult(
        system=model.system_id, gait=gait.name, cycles=n, method=method,
        fiber_coordinates=tuple(model.fiber_coordinates), net=np.asarray(net),
        net_matrix=group.matrix(net), per_cycle=np.asarray(per_cycle), zeta=np.asarray(zeta),
        I_geo=i_geo, I_dyn=i_dyn, rho_final=rho_final, gait_type=kind,
        min_singular_distance=dist, t=t_s, r=gait.r(t_s), g=g_s, rho=rho_s,
        error_estimate=err, g_dot=gd_s)


@dataclass(frozen=True)
class Prediction:
    """
    Body motion predicted for a sampled base trajectory.

    :param t: sample times (N,).
    :param g: group coordinates (N, l), angles unwrapped.
    :param rho: scaled momentum (l-k, N) or None.
    :param xi: body velocity (N, l) at the samples.
    """

    t: np.ndarray
    g: np.ndarray
    rho: np.ndarray | None
    xi: np.ndarray


def predict_motion(model: Any, t: np.ndarray, r: np.ndarray, *, r_dot: np.ndarray | None = None,
                   g0: np.ndarray | None = None, rho0: float | np.ndarray = 0.0,
                   substeps: int = 4) -> Prediction:
    """
    Predict the body motion for an arbitrary sampled base trajectory (open or closed).

    The samples are interpolated by a C^2 cubic spline (or a cubic Hermite spline when
    ``r_dot`` is given); rho and g then follow the reduced equations (eqs. 5.7-5.9) with the
    sixth-order Magnus method, ``substeps`` steps per sample interval. Starting momentum
    ``rho0`` may be nonzero (for an approach segment after a previous motion).

    :param model: a CompiledModel.
    :param t: increasing sample times (N >= 2).
    :param r: base samples, shape (m, N).
    :param r_dot: optional base velocities (m, N).
    :param g0: initial group coordinates (default identity).
    :param rho0: initial scaled momentum (scalar or (l-k,)).
    :param substeps: Magnus steps per sample interval.
    :returns: a :class:`Prediction` at the sample times.
    :raises GaitError: on malformed samples.
    """
    from scipy.interpolate import CubicHermiteSpline, CubicSpline

    t = np.asarray(t, dtype=float)
    r = np.atleast_2d(np.asarray(r, dtype=float))
    if t.ndim != 1 or t.size < 2 or not np.all(np.diff(t) > 0):
        raise GaitError('t must be an increasing 1-D array of at least 2 samples.')
    if r.shape != (int(model.m), t.size):
        raise GaitError(f'r must have shape ({model.m}, {t.size}), got {r.shape}.')
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(t))):
        raise GaitError('t and r must be finite.')
    if r_dot is not None:
        spline = CubicHermiteSpline(t, r, np.asarray(r_dot, dtype=float), axis=1)
    else:
        spline = CubicSpline(t, r, axis=1, bc_type='not-a-knot' if t.size > 3 else 'natural')
    dspline = spline.derivative()
    group = model.group
    p = int(model.l - model.k) if model.has_momentum else 0
    rho0v = np.broadcast_to(np.asarray(rho0, dtype=float).ravel(), (p,)).copy() \
        if p else np.zeros(0)
    k = max(1, int(substeps))
    # k equal steps in every sample interval (the samples themselves are edges k apart)
    split = (t[:-1, None] + np.diff(t)[:, None] * (np.arange(k) / k)[None, :]).ravel()
    edges = np.concatenate([split, t[-1:]])
    a, h = edges[:-1], np.diff(edges)
    sel = np.arange(0, edges.size, k)  # the edges that are sample times
    tn = (a[:, None] + h[:, None] * _C3[None, :]).ravel()
    # A and Gamma-bar at the Magnus nodes and at the samples, in one call each (the model's
    # functions cost mostly per call, not per point).
    nodes = np.concatenate([tn, t])
    rn, rdn = spline(nodes), dspline(nodes)
    xi_all = -np.einsum('ijn,jn->in', np.asarray(model.A(rn)), rdn)
    rho_edges = None
    if p:
        from gait_mechanics.momentum_path import rho_on_steps
        rho_edges, rho_in, _ = rho_on_steps(model, spline, dspline, edges, _C3, rho0v)
        rho_all = np.concatenate([rho_in.reshape(p, -1), rho_edges[:, sel]], axis=1)
        xi_all = xi_all + np.einsum('ipn,pn->in', np.asarray(model.Gamma_bar(rn)), rho_all)
    xi, xi_s = xi_all[:, :tn.size], xi_all[:, tn.size:]
    xi3 = xi.T.reshape(a.size, 3, -1)
    steps = group.exp_matrix(magnus6_steps(group, xi3, h))
    mats = np.empty((a.size + 1, *steps.shape[1:]))
    mats[0] = group.matrix(np.zeros(group.dim) if g0 is None else np.asarray(g0, float))
    for n in range(a.size):
        mats[n + 1] = mats[n] @ steps[n]
    coords = group.coords(mats)
    if group.angle_indices:
        idx = list(group.angle_indices)
        coords[:, idx] = np.unwrap(coords[:, idx], axis=0)
    if g0 is not None and group.angle_indices:
        g0a = np.asarray(g0, dtype=float)
        for i in group.angle_indices:
            coords[:, i] += 2 * math.pi * round((g0a[i] - coords[0, i]) / (2 * math.pi))
    return Prediction(t, coords[sel], None if rho_edges is None else rho_edges[:, sel],
                      xi_s.T)


def momentum_from_velocity(model: Any, r: np.ndarray, r_dot: np.ndarray,
                           xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """
    Return the scaled momentum that explains a measured body velocity, and what it leaves.

    Eq. 5.9, ``xi = -A(r) r_dot + Gamma_bar(r) rho``, solved for rho by least squares:
    ``Gamma_bar(r) rho = xi + A(r) r_dot`` (l equations, l - k unknowns). A system without
    momentum (purely mechanical: zero momentum by assumption; principally kinematic) has
    ``xi = -A r_dot`` and an empty rho. The remainder ``xi - (-A r_dot + Gamma_bar rho)`` is
    zero when the measurement obeys the model; a nonzero one is a model violation (slip, an
    external push, a non-zero momentum of a purely mechanical system).

    :param model: a CompiledModel.
    :param r: shape (m,).
    :param r_dot: shape velocity (m,).
    :param xi: body velocity (l,), body frame.
    :returns: rho (l - k,) or (0,), and the unexplained body velocity (l,).
    :raises GaitError: on arrays of the wrong size or non-finite values.
    """
    r = np.asarray(r, dtype=float).ravel()
    r_dot = np.asarray(r_dot, dtype=float).ravel()
    xi = np.asarray(xi, dtype=float).ravel()
    m, nl = int(model.m), int(model.l)
    if r.size != m or r_dot.size != m or xi.size != nl:
        raise GaitError(f'momentum_from_velocity needs r and r_dot of {m} and xi of {nl} '
                        f'values, got {r.size}, {r_dot.size} and {xi.size}.')
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(r_dot)) and np.all(np.isfinite(xi))):
        raise GaitError('momentum_from_velocity: r, r_dot and xi must be finite.')
    b = xi + np.asarray(model.A(r), dtype=float).reshape(nl, m) @ r_dot
    if not model.has_momentum:
        return np.zeros(0), b
    p = int(model.l - model.k)
    G = np.asarray(model.Gamma_bar(r), dtype=float).reshape(nl, p)
    rho, *_ = np.linalg.lstsq(G, b, rcond=None)
    return rho, b - G @ rho
