"""
Gait optimisation with exact gradients (issue 13; the thesis' Section 9.5 question).

The gait is a Fourier series of order N per base variable (closed by construction,
:class:`~gait_mechanics.sensitivity.FourierLayout`).  The objective is computed from the net
motion per cycle of the reduced equations from the identity at rest
(:func:`~gait_mechanics.sensitivity.net_motion`), whose gradient with respect to the
coefficients is exact, and maximised with scipy's SLSQP:

- ``displacement``: ``d . net`` for a unit direction d of the fiber coordinates, with the
  motion in the directions orthogonal to d held to zero (equality constraints);
- ``efficiency``: ``d . net / length`` (length in the shape metric, see sensitivity);
- ``speed``: ``d . net / T`` at the given period T.

Inequality constraints: the gait length ``<= L`` (``length``; by default the start gait's
own length, so that the optimum is compared with the start under the same budget), the
system's joint limits and a margin from the singular set (``sign * singular_value >=
margin``), each on a grid of phases.  The returned net motion is re-checked by the
sixth-order Magnus simulation (:func:`gait_mechanics.simulate.simulate`).  The first-order
optimality (KKT) residual is the least-squares residual of ``grad f = J_eq^T mu + J_act^T
lambda`` (``lambda >= 0`` for the active inequalities) relative to ``|grad f|``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
import math
import time
from typing import Any

import numpy as np

from gait_mechanics.errors import GaitError, ModelError
from gait_mechanics.sensitivity import FourierLayout, METRICS, NetMotion, net_motion

__all__ = ['OBJECTIVES', 'OptimizationResult', 'Problem', 'build_problem', 'expressions',
           'fourier_gait', 'gait_length',
           'optimize', 'parse_direction', 'start_coefficients']

OBJECTIVES = ('displacement', 'efficiency', 'speed')
TWO_PI = 2.0 * math.pi
#: Phases per harmonic at which joint limits and the singular margin are imposed (16 N in
#: all; the SLSQP subproblem's cost grows with their number). The returned
#: ``limit_violation`` is measured on a fine grid between them.
SAMPLES_PER_HARMONIC = 16
#: What objective and constraints report at a trial point on the singular set.
_POISON = 1e12


def parse_direction(fiber_coordinates: Sequence[str], text: str | Sequence[float]
                    ) -> tuple[np.ndarray, str]:
    """
    Return the unit direction and its label from a coordinate name or a vector.

    ``'x'``, ``'-theta'`` (a fiber coordinate with an optional sign) or ``'1,0,0'`` /
    a sequence of l numbers (normalised).

    :raises GaitError: for an unknown name, a wrong length or a zero vector.
    """
    names = list(fiber_coordinates)
    l = len(names)  # noqa: E741 (the thesis name)
    if isinstance(text, str):
        word = text.strip()
        sign = 1.0
        if word[:1] in '+-' and word[1:] in names:
            sign = -1.0 if word[0] == '-' else 1.0
            word = word[1:]
        if word in names:
            vec = np.zeros(l)
            vec[names.index(word)] = sign
            return vec, text.strip()
        try:
            values = [float(v) for v in word.split(',')]
        except ValueError:
            raise GaitError(f'direction must be one of {", ".join(names)} (optionally with a '
                            f'sign) or {l} comma-separated numbers, got {text!r}.') from None
    else:
        values = [float(v) for v in text]
    vec = np.asarray(values, dtype=float)
    if vec.size != l or not np.all(np.isfinite(vec)) or np.linalg.norm(vec) == 0:
        raise GaitError(f'direction must have {l} finite components, not all zero '
                        f'({", ".join(names)}), got {text!r}.')
    vec = vec / np.linalg.norm(vec)
    return vec, ','.join(f'{v:.6g}' for v in vec)


def fourier_gait(layout: FourierLayout, coefficients: np.ndarray, *, period: float = TWO_PI,
                 name: str = 'optimum', description: str = '') -> Any:
    """Return the :class:`~gait_mechanics.gaits.FourierGait` of a coefficient vector."""
    from gait_mechanics.gaits import FourierGait

    a0, a, b = layout.split(coefficients)
    return FourierGait(a0=tuple(float(v) for v in a0),
                       a=tuple(tuple(float(v) for v in row) for row in a),
                       b=tuple(tuple(float(v) for v in row) for row in b),
                       period=period, name=name, description=description)


def expressions(layout: FourierLayout, coefficients: np.ndarray) -> list[str]:
    """Return one whitelist expression in t (the phase, [0, 2 pi)) per base variable."""
    a0, a, b = layout.split(coefficients)
    out = []
    for i in range(layout.m):
        text = f'{a0[i]:.17g}'
        for k in range(layout.order):
            for value, fn in ((a[i, k], 'cos'), (b[i, k], 'sin')):
                sign = '-' if value < 0 else '+'
                text += f' {sign} {abs(value):.17g}*{fn}({k + 1}*t)'
        out.append(text)
    return out


def gait_length(model: Any, gait: Any, metric: str = 'kinetic', samples: int = 4096) -> float:
    """
    Return the length of any gait in the shape metric (midpoint rule on a fine grid).

    Used for the start and library gaits (piecewise ones included); Fourier gaits get the
    exact-gradient length of :func:`net_motion`.
    """
    from gait_mechanics.sensitivity import _metric, _model_at

    T = float(gait.period)
    t = (np.arange(samples) + 0.5) * T / samples
    r, rd = gait.r(t), gait.r_dot(t)
    G, _ = _metric(model, r, _model_at(model, r, False), metric, False)
    q = np.einsum('jn,jkn,kn->n', rd, G, rd)
    return float(np.sum(np.sqrt(np.maximum(q, 0.0))) * T / samples)


def start_coefficients(model: Any, layout: FourierLayout, start: str | None,
                       direction: np.ndarray, *, period: float = TWO_PI,
                       parameter_set: str | None = None) -> tuple[np.ndarray, str, Any]:
    """
    Return the start coefficients (the order-N projection of a library gait), its name, gait.

    With ``start`` None the library gait whose projection moves most along ``direction`` is
    taken.

    :raises GaitError: for an unknown gait name.
    """
    from gait_mechanics.gaits import get_spec, library_gaits

    specs = [get_spec(model.system_id, start)] if start is not None else \
        list(library_gaits(model.system_id))
    best = None
    for spec in specs:
        gait = spec.gait.with_(period=period)
        s = np.linspace(0.0, TWO_PI, max(256, 8 * layout.order), endpoint=False)
        c = layout.project(gait.r(s / gait.omega))
        if start is not None:
            return c, spec.name, gait
        try:
            value = float(direction @ net_motion(model, layout, c, period=period, steps=64).net)
        except (ModelError, GaitError):
            continue
        if best is None or value > best[0]:
            best = (value, c, spec.name, gait)
    if best is None:
        raise GaitError(f'{model.system_id}: no library gait to start from; give --start.')
    return best[1], best[2], best[3]


@dataclass
class Problem:
    """
    One optimisation problem in the coefficients (objective to minimise and constraints).

    Evaluations of the net motion are cached per coefficient vector, so objective and
    constraints at one point cost one integration; ``nfev`` / ``njev`` count the calls.
    """

    model: Any
    layout: FourierLayout
    direction: np.ndarray
    objective: str = 'displacement'
    metric: str = 'kinetic'
    period: float = TWO_PI
    steps: int = 128
    length_bound: float | None = None
    limits: tuple[tuple[float, float], ...] | None = None
    margin: float = 5e-2
    singular_sign: float = 1.0
    #: False: integrate without sensitivities unless a Jacobian is asked for (the plain
    #: integration a finite-difference optimiser needs).
    gradient: bool = True
    #: (joint-limit, margin) tightening of the sampled constraints, raised by
    #: :func:`optimize` when the optimum violates the true limits between the samples.
    tighten: tuple[float, float] = (0.0, 0.0)
    #: factor of the objective handed to scipy (SLSQP's first step is about |scale * grad|).
    scale: float = 1.0
    nfev: int = 0
    njev: int = 0
    _last: tuple[bytes, NetMotion] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        """Build the fixed parts: the orthogonal complement and the sample basis."""
        if self.objective not in OBJECTIVES:
            raise GaitError(f'objective must be one of {", ".join(OBJECTIVES)}, got '
                            f'{self.objective!r}.')
        if self.metric not in METRICS:
            raise GaitError(f'metric must be one of {", ".join(METRICS)}, got '
                            f'{self.metric!r}.')
        d = self.direction.reshape(-1, 1)
        u, _, _ = np.linalg.svd(d, full_matrices=True)
        self.complement = u[:, 1:].T                       # (l-1, l), rows orthonormal
        s = np.linspace(0.0, TWO_PI, max(16, SAMPLES_PER_HARMONIC * self.layout.order),
                        endpoint=False)
        self.sample_basis, _ = self.layout.basis(s)        # (2N+1, S)

    # -- evaluation ----------------------------------------------------------------------
    def evaluate(self, c: np.ndarray, need_grad: bool = False) -> NetMotion | None:
        """
        Return the (cached) net motion of the coefficients c.

        None when the gait reaches the singular set between the constraint samples (a trial
        point of the line search): the objective and constraints then report a point far
        worse than any feasible one, so the line search steps back.
        """
        key = np.asarray(c, dtype=float).tobytes()
        stale = self._last is None or self._last[0] != key or (
            need_grad and self._last[1] is not None and self._last[1].length_grad.size == 0)
        if stale:
            try:
                nm: NetMotion | None = net_motion(self.model, self.layout, c,
                                                  period=self.period, steps=self.steps,
                                                  metric=self.metric,
                                                  gradient=self.gradient or need_grad)
            except ModelError:
                nm = None
            self._last = (key, nm)
        return self._last[1]

    def _required(self, c: np.ndarray, need_grad: bool = True) -> NetMotion:
        nm = self.evaluate(c, need_grad)
        if nm is None:
            raise GaitError(f'{self.model.system_id}: the gait reaches the singular set.')
        return nm

    def value(self, nm: NetMotion | None) -> tuple[float, np.ndarray]:
        """Return the objective to maximise and its gradient."""
        if nm is None:
            return -_POISON, np.zeros(self.layout.size)
        disp = float(self.direction @ nm.net)
        grad = self.direction @ nm.net_jac
        if self.objective == 'efficiency':
            return disp / nm.length, grad / nm.length - disp * nm.length_grad / nm.length ** 2
        if self.objective == 'speed':
            return disp / self.period, grad / self.period
        return disp, grad

    def f(self, c: np.ndarray) -> float:
        """Return minus the objective (scipy minimises)."""
        self.nfev += 1
        return -self.scale * self.value(self.evaluate(c))[0]

    def grad(self, c: np.ndarray) -> np.ndarray:
        """Return the exact gradient of :meth:`f`."""
        self.njev += 1
        return -self.scale * self.value(self._required(c))[1]

    def eq(self, c: np.ndarray) -> np.ndarray:
        """Return the motion orthogonal to the direction (held to zero)."""
        nm = self.evaluate(c)
        if nm is None:
            return np.full(self.complement.shape[0], _POISON)
        return self.complement @ nm.net

    def eq_jac(self, c: np.ndarray) -> np.ndarray:
        """Return d eq / dc."""
        return self.complement @ self._required(c).net_jac

    def _shapes(self, c: np.ndarray) -> np.ndarray:
        return np.asarray(c, dtype=float).reshape(self.layout.m, -1) @ self.sample_basis

    def _limit_jac(self) -> np.ndarray:
        m, Q = self.layout.m, self.layout.per_variable
        S = self.sample_basis.shape[1]
        out = np.zeros((m, S, m * Q))
        for i in range(m):
            out[i, :, i * Q:(i + 1) * Q] = self.sample_basis.T
        return out

    def ineq(self, c: np.ndarray) -> np.ndarray:
        """Return the inequality constraints (all >= 0)."""
        parts = []
        if self.length_bound is not None:
            nm = self.evaluate(c)
            parts.append(np.array([self.length_bound - (_POISON if nm is None else nm.length)]))
        r = self._shapes(c)
        if self.limits is not None:
            for i, (lo, hi) in enumerate(self.limits):
                if math.isfinite(hi):
                    parts.append(hi - self.tighten[0] - r[i])
                if math.isfinite(lo):
                    parts.append(r[i] - lo - self.tighten[0])
        if self.margin > 0:
            parts.append(self.singular_sign * np.asarray(self.model.singular_value(r))
                         - self.margin - self.tighten[1])
        return np.concatenate(parts) if parts else np.zeros(0)

    def ineq_jac(self, c: np.ndarray) -> np.ndarray:
        """Return d ineq / dc."""
        parts = []
        if self.length_bound is not None:
            parts.append(-self._required(c).length_grad[None])
        L = self._limit_jac()
        if self.limits is not None:
            for i, (lo, hi) in enumerate(self.limits):
                if math.isfinite(hi):
                    parts.append(-L[i])
                if math.isfinite(lo):
                    parts.append(L[i])
        if self.margin > 0:
            r = self._shapes(c)
            dsv = np.asarray(self.model.singular_value_jacobian(r))       # (m, S)
            parts.append(self.singular_sign * np.einsum('is,isP->sP', dsv, L))
        return np.concatenate(parts) if parts else np.zeros((0, self.layout.size))

    def limit_violations(self, c: np.ndarray, samples: int = 2048) -> tuple[float, float]:
        """Return the largest (joint-limit, margin) violations on a fine grid (>= 0)."""
        r, _ = self.layout.curve(c, np.linspace(0.0, TWO_PI, samples, endpoint=False))
        joint = margin = 0.0
        for i, (lo, hi) in enumerate(self.limits or ()):
            joint = max(joint, float(np.max(r[i] - hi)), float(np.max(lo - r[i])))
        if self.margin > 0:
            sv = self.singular_sign * np.asarray(self.model.singular_value(r))
            margin = max(margin, float(np.max(self.margin - sv)))
        return joint, margin

    def limit_violation(self, c: np.ndarray, samples: int = 2048) -> float:
        """Return the largest violation of the joint limits and the margin on a fine grid."""
        return max(self.limit_violations(c, samples))

    def constraints(self, exact: bool = True) -> list[dict[str, Any]]:
        """Return the SLSQP constraint dicts (with or without the exact Jacobians)."""
        out = []
        if self.complement.shape[0]:
            out.append({'type': 'eq', 'fun': self.eq, **({'jac': self.eq_jac} if exact else {})})
        if self.length_bound is not None or self.limits is not None or self.margin > 0:
            out.append({'type': 'ineq', 'fun': self.ineq,
                        **({'jac': self.ineq_jac} if exact else {})})
        return out

    def kkt(self, c: np.ndarray, active_tol: float = 1e-6,
            multipliers: np.ndarray | None = None) -> tuple[float, float]:
        """
        Return (relative KKT residual, max constraint violation) at c.

        The residual is the smaller of two certificates, both relative to |grad f|: the
        solver's own multipliers (equality first, then inequality, as SLSQP returns them),
        ``|grad f - J^T lambda|`` plus the complementarity ``max |lambda_i h_i|`` and any
        negative inequality multiplier; and the least-squares multipliers of the active set
        (``h_i <= active_tol``, ``lambda >= 0``).
        """
        from scipy.optimize import lsq_linear

        g = self.grad(c)
        best = math.inf
        if multipliers is not None:
            lam = np.asarray(multipliers, dtype=float)
            Jall = [self.eq_jac(c)] if self.complement.shape[0] else []
            h_all = self.ineq(c)
            if h_all.size:
                Jall.append(self.ineq_jac(c))
            if Jall and lam.size == sum(J.shape[0] for J in Jall):
                Jm = np.concatenate(Jall)
                ne = Jm.shape[0] - h_all.size
                li = lam[ne:]
                gn0 = max(float(np.linalg.norm(g)), 1e-300)
                stat = float(np.linalg.norm(g - Jm.T @ lam)) / gn0
                comp = float(np.max(np.abs(li * h_all), initial=0.0)) / gn0
                dual = float(max(0.0, -np.min(li, initial=0.0))) / gn0
                best = max(stat, comp, dual)
        rows, bounds_lo = [], []
        viol = 0.0
        if self.complement.shape[0]:
            e = self.eq(c)
            viol = max(viol, float(np.max(np.abs(e))))
            rows.append(self.eq_jac(c))
            bounds_lo += [-np.inf] * e.size
        h = self.ineq(c)
        if h.size:
            viol = max(viol, float(max(0.0, -np.min(h))))
            act = h <= active_tol * max(1.0, float(np.max(np.abs(h))))
            if np.any(act):
                rows.append(self.ineq_jac(c)[act])
                bounds_lo += [0.0] * int(np.sum(act))
        gn = float(np.linalg.norm(g))
        if not rows:
            return min(best, gn / max(gn, 1e-300)), viol
        Jc = np.concatenate(rows)
        sol = lsq_linear(Jc.T, g, bounds=(np.array(bounds_lo), np.full(len(bounds_lo), np.inf)))
        return min(best, float(np.linalg.norm(Jc.T @ sol.x - g)) / max(gn, 1e-300)), viol


@dataclass(frozen=True)
class OptimizationResult:
    """The outcome of :func:`optimize` (``to_json`` gives the keys of issue 13)."""

    system: str
    direction: str
    direction_vector: tuple[float, ...]
    objective: str
    value: float
    net: tuple[float, ...]
    #: max |net (Magnus, adaptive) - net of the fixed-step objective| at the optimum.
    discretisation_error: float
    length: float
    metric: str
    expressions: tuple[str, ...]
    coefficients: tuple[float, ...]
    order: int
    period: float
    kkt_residual: float
    constraint_violation: float
    #: max violation of joint limits and singular margin between the constraint samples.
    limit_violation: float
    iterations: int
    nfev: int
    njev: int
    seconds: float
    start: str
    start_value: float
    length_bound: float | None
    success: bool
    message: str
    fiber_coordinates: tuple[str, ...]
    base_coordinates: tuple[str, ...]

    def to_json(self) -> dict[str, Any]:
        """Return the JSON object of ``gaitplan optimize --json``."""
        return {
            'system': self.system, 'direction': self.direction,
            'direction_vector': list(self.direction_vector), 'objective': self.objective,
            'value': self.value, 'net': list(self.net),
            'discretisation_error': self.discretisation_error, 'length': self.length,
            'metric': self.metric, 'expressions': list(self.expressions),
            'coefficients': list(self.coefficients), 'order': self.order,
            'period': self.period, 'kkt_residual': self.kkt_residual,
            'constraint_violation': self.constraint_violation,
            'limit_violation': self.limit_violation,
            'iterations': self.iterations, 'objective_evaluations': self.nfev,
            'gradient_evaluations': self.njev, 'seconds': self.seconds, 'start': self.start,
            'start_value': self.start_value, 'length_bound': self.length_bound,
            'success': self.success, 'message': self.message,
            'fiber_coordinates': list(self.fiber_coordinates),
            'base_coordinates': list(self.base_coordinates),
        }


def build_problem(model: Any, direction: np.ndarray, start_c: np.ndarray, layout: FourierLayout,
                  *, objective: str = 'displacement', metric: str = 'kinetic',
                  period: float = TWO_PI, steps: int = 128, length: float | None = None,
                  start_length: float | None = None, margin: float = 5e-2) -> Problem:
    """Return the :class:`Problem` (length bound: ``length``, else the start's length)."""
    s = np.linspace(0.0, TWO_PI, 256, endpoint=False)
    r0, _ = layout.curve(start_c, s)
    sv = np.asarray(model.singular_value(r0))
    sign = 1.0 if float(np.median(sv)) >= 0 else -1.0
    if length is not None and not (math.isfinite(length) and length > 0):
        raise GaitError(f'length must be a positive number, got {length!r}.')
    bound = length if length is not None else start_length
    prob = Problem(model=model, layout=layout, direction=direction, objective=objective,
                   metric=metric, period=period, steps=steps, length_bound=bound,
                   limits=model.joint_limits, margin=margin, singular_sign=sign)
    prob.complement = _moving_complement(prob, start_c)
    return prob


def _moving_complement(prob: Problem, c0: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
    """
    Return the rows of the complement along which the net motion can change at c0.

    Some systems cannot move in some directions at all (the floating snakes conserve a zero
    momentum: x and y stay 0 for every gait); holding those to zero would give SLSQP an
    equality constraint with a zero Jacobian. The complement is rotated onto the singular
    vectors of ``complement @ d net/dc`` and the rows with singular value below
    ``rtol * |d net/dc|`` are dropped when the motion along them is zero as well.
    """
    nm = prob._required(c0)
    Jc = prob.complement @ nm.net_jac
    if Jc.shape[0] == 0:
        return prob.complement
    U, sv, _ = np.linalg.svd(Jc, full_matrices=True)
    sv = np.concatenate([sv, np.zeros(Jc.shape[0] - sv.size)])
    rows = U.T @ prob.complement
    scale = max(float(np.linalg.norm(nm.net_jac)), 1e-300)
    values = rows @ nm.net
    keep = (sv > rtol * scale) | (np.abs(values) > rtol * max(1.0, float(np.abs(nm.net).max())))
    return rows[keep]


def optimize(system: str, direction: str | Sequence[float], *, objective: str = 'displacement',
             length: float | None = None, order: int = 4, start: str | None = None,
             start_coefficients_: np.ndarray | None = None, period: float = TWO_PI,
             coordinates: str = 'body', params: Mapping[str, float] | None = None,
             parameter_set: str | None = None, metric: str = 'kinetic', steps: int = 128,
             margin: float = 5e-2, tol: float = 1e-10, maxiter: int = 300,
             gradients: str = 'exact', step: float = 0.05,
             progress: Callable[[str], None] | None = None) -> OptimizationResult:
    """
    Optimise a Fourier gait of ``system`` along ``direction`` (see the module docstring).

    :param system: catalog id.
    :param direction: a fiber coordinate ('x', '-theta') or l numbers.
    :param objective: 'displacement', 'efficiency' or 'speed'.
    :param length: gait-length bound (Section 9.5); default the start gait's length.
    :param order: Fourier order N per base variable.
    :param start: library gait to start from (default: the one moving most along d).
    :param start_coefficients_: explicit start coefficients (overrides ``start``).
    :param period: seconds per cycle (matters for systems with momentum and for 'speed').
    :param coordinates: 'body' (the thesis' body frame; the only one implemented).
    :param metric: 'kinetic' or 'euclidean'.
    :param steps: Runge-Kutta steps per cycle of the objective.
    :param margin: minimum |singular value| along the gait.
    :param tol: SLSQP's ftol.
    :param gradients: 'exact' or 'fd' (scipy's finite differences, for the benchmark).
    :param step: size of SLSQP's first step in the coefficients (the objective is scaled by
        ``step / |grad|`` at the start; SLSQP starts from the identity Hessian).
    :param progress: called with one line per iteration.
    """
    from scipy.optimize import minimize

    from gait_mechanics.gaits.base import check_period
    from gait_mechanics.model import load_model
    from gait_mechanics.simulate import simulate

    if coordinates != 'body':
        raise GaitError(f"coordinates {coordinates!r} are not implemented; use 'body'.")
    if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= 12:
        raise GaitError(f'order must be an integer in 1..12, got {order!r}.')
    if gradients not in ('exact', 'fd'):
        raise GaitError(f"gradients must be 'exact' or 'fd', got {gradients!r}.")
    period = check_period(period)
    t0 = time.perf_counter()
    model = load_model(system, params, parameter_set)
    if objective == 'speed' and not model.has_momentum:
        raise GaitError(f"objective 'speed' needs a system with momentum; {system} has none "
                        '(its motion per cycle does not depend on the period).')
    dvec, dlabel = parse_direction(model.fiber_coordinates, direction)
    layout = FourierLayout(model.m, order)
    start_gait = None
    if start_coefficients_ is not None:
        c0 = np.asarray(start_coefficients_, dtype=float).reshape(-1)
        if c0.size != layout.size:
            raise GaitError(f'start coefficients must have {layout.size} entries.')
        start_name = 'coefficients'
        start_gait = fourier_gait(layout, c0, period=period)
    else:
        c0, start_name, start_gait = start_coefficients(model, layout, start, dvec,
                                                        period=period)
    start_len = gait_length(model, start_gait, metric)
    prob = build_problem(model, dvec, c0, layout, objective=objective, metric=metric,
                         period=period, steps=steps, length=length, start_length=start_len,
                         margin=margin)
    start_value, g0 = prob.value(prob._required(c0))
    prob.scale = step / max(float(np.linalg.norm(g0)), 1e-12)
    it = [0]

    def callback(xk: np.ndarray, *_: Any) -> None:
        it[0] += 1
        nm = prob.evaluate(xk)
        if progress is not None and nm is not None:
            progress(f'iteration {it[0]}: {objective} {prob.value(nm)[0]:.6g}, net '
                     f'{np.round(nm.net, 6).tolist()}, length {nm.length:.4g}')

    exact = gradients == 'exact'
    prob.gradient = exact
    c = c0
    iterations = 0
    for _ in range(4):  # tighten the sampled limits until the curve keeps the true ones
        res = minimize(prob.f, c, jac=prob.grad if exact else None, method='SLSQP',
                       constraints=prob.constraints(exact), callback=callback,
                       options={'ftol': tol, 'maxiter': maxiter})
        c = np.asarray(res.x, dtype=float)
        iterations += int(res.nit)
        joint, marg = prob.limit_violations(c)
        if joint <= 1e-9 and marg <= 1e-9:
            break
        prob.tighten = (prob.tighten[0] + 1.2 * joint, prob.tighten[1] + 1.2 * marg)
        if progress is not None:
            progress(f'the gait leaves the limits between the samples by {joint:.2e} '
                     f'(joints), {marg:.2e} (margin); tightening and solving again')
    nfev, njev = prob.nfev, prob.njev
    kkt, viol = prob.kkt(c, multipliers=getattr(res, 'multipliers', None))
    nm = prob._required(c)
    value = prob.value(nm)[0]
    gait = fourier_gait(layout, c, period=period)
    net = simulate(model, gait).net                 # the exact net motion, re-checked
    return OptimizationResult(
        system=system, direction=dlabel, direction_vector=tuple(float(v) for v in dvec),
        objective=objective, value=float(value), net=tuple(float(v) for v in net),
        discretisation_error=float(np.max(np.abs(np.asarray(net) - nm.net))),
        length=float(nm.length), metric=metric,
        expressions=tuple(expressions(layout, c)), coefficients=tuple(float(v) for v in c),
        order=order, period=float(period), kkt_residual=float(kkt),
        constraint_violation=float(viol), limit_violation=prob.limit_violation(c),
        iterations=iterations, nfev=nfev, njev=njev,
        seconds=time.perf_counter() - t0, start=start_name, start_value=float(start_value),
        length_bound=None if prob.length_bound is None else float(prob.length_bound),
        success=bool(res.success), message=str(res.message),
        fiber_coordinates=tuple(model.fiber_coordinates),
        base_coordinates=tuple(model.base_coordinates))
