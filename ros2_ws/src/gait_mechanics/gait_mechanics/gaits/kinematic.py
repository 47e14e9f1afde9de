"""
Principally-kinematic gaits: closed integral curves of the rho = 0 directions (Section 6.4).

For a mixed system with one momentum component and a 2-D base, rho stays zero along a shape
path exactly when r_dot^T Sigma(r) r_dot = 0 (eq. 5.8 with rho(0) = 0). Where Sigma is
indefinite this cone is two lines: the null directions
``d = normalize(sqrt(-lambda_2) e_1 +- sqrt(lambda_1) e_2)`` of the eigen-decomposition
``Sigma = lambda_1 e_1 e_1^T + lambda_2 e_2 e_2^T`` (lambda_1 > 0 > lambda_2). A purely
kinematic gait is a closed chain of integral curves of these two direction fields (the
snakeboard's lines a1 = const, a2 = const; the VI snakeboard's nearly diagonal curves of
Fig. 7.34).

:func:`kinematic_loop` integrates legs along the fields by arclength (DOP853 at
rtol 1e-12; on each leg the branch is the null direction closest to the leg's hint) and closes
each loop by solving for the lengths of its last two legs (Newton on the end-point gap).
:class:`KinematicGait` traverses the legs with the smooth time law of the polygons (velocity
and acceleration zero at the corners); each leg is a Chebyshev interpolant in arclength of
the integrated curve (degree 64 by default), so r, r_dot and r_ddot are exact derivatives of
one curve that is smooth on every leg.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from gait_mechanics.errors import GaitError
from gait_mechanics.gaits.base import Gait, TWO_PI
from gait_mechanics.gaits.piecewise import smooth_step

__all__ = ['KinematicGait', 'Leg', 'LoopSpec', 'kinematic_loop', 'null_directions']


def _sigma_fn(model: Any) -> Any:
    """Return a fast point evaluator of Sigma (the compiled function when available)."""
    raw = getattr(getattr(model, '_module', None), 'Sigma', None)
    params = list(getattr(model, 'parameters', {}).values())
    if raw is not None:
        return lambda r: np.asarray(raw(float(r[0]), float(r[1]), *params), dtype=float)
    return lambda r: np.asarray(model.Sigma(np.asarray(r, float).reshape(2, 1)))[0, :, :, 0]


def null_directions(model: Any, r: np.ndarray,
                    sigma: Any = None) -> tuple[np.ndarray, np.ndarray]:
    """
    Return the two unit null directions of Sigma(r) (each shape (2,)).

    :raises GaitError: where Sigma is definite (no rho = 0 direction exists).
    """
    S = (sigma or _sigma_fn(model))(np.asarray(r, dtype=float)).reshape(2, 2)
    lam, vec = np.linalg.eigh(0.5 * (S + S.T))
    if not (lam[0] < 0.0 < lam[1]):
        if np.max(np.abs(lam)) < 1e-14:
            raise GaitError(f'Sigma vanishes at r = {np.round(r, 6).tolist()}: every '
                            'direction keeps rho = 0; use a polygon there.')
        raise GaitError(f'Sigma is definite at r = {np.round(r, 6).tolist()}: no direction '
                        'keeps rho = 0.')
    a, b = np.sqrt(-lam[0]), np.sqrt(lam[1])
    d1 = b * vec[:, 0] + a * vec[:, 1]
    d2 = b * vec[:, 0] - a * vec[:, 1]
    return d1 / np.linalg.norm(d1), d2 / np.linalg.norm(d2)


def _field(model: Any, sigma: Any, r: np.ndarray, hint: np.ndarray) -> np.ndarray:
    """Return the null direction closest to ``hint``, oriented along it."""
    d1, d2 = null_directions(model, r, sigma)
    d = d1 if abs(d1 @ hint) >= abs(d2 @ hint) else d2
    return d if d @ hint >= 0 else -d


@dataclass(frozen=True, eq=False)
class Leg:
    """
    One integral-curve leg as a Chebyshev interpolant in arclength.

    :param coef: Chebyshev coefficients of the two base variables in x = 2 sigma/L - 1,
        shape (2, N).
    :param length: arclength L of the leg.
    :param start: first point (2,).
    :param end: last point (2,).
    """

    coef: np.ndarray
    length: float
    start: np.ndarray
    end: np.ndarray

    @cached_property
    def _derivs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        from numpy.polynomial import chebyshev as cheb

        c0 = self.coef.T                       # (N, 2): both variables in one polynomial
        c1 = cheb.chebder(c0, 1) * (2.0 / self.length)
        c2 = cheb.chebder(c0, 2) * (2.0 / self.length) ** 2
        return c0, c1, c2

    def curve(self, sigma: np.ndarray, order: int) -> np.ndarray:
        """Return d^order c / d sigma^order at arclengths sigma, shape (2, N)."""
        x = np.clip(2.0 * np.asarray(sigma, dtype=float).reshape(-1) / self.length - 1.0,
                    -1.0, 1.0)
        c = self._derivs[order]                 # (N, 2)
        k = np.arange(c.shape[0], dtype=float)
        T = np.cos(np.outer(k, np.arccos(x)))   # T_k(x) = cos(k arccos x)
        return c.T @ T


def _integrate_leg(model: Any, start: np.ndarray, hint: np.ndarray, length: float,
                   nodes: int, sigma: Any = None, *, dense: bool = True) -> Leg:
    """Integrate one leg by arclength (DOP853, rtol 1e-12) and sample ``nodes`` intervals."""
    from scipy.integrate import solve_ivp

    sigma = sigma or _sigma_fn(model)
    hint = np.asarray(hint, dtype=float) / np.linalg.norm(hint)
    length = float(length)
    n = max(2, int(nodes))
    sol = solve_ivp(lambda _s, y: _field(model, sigma, y, hint), (0.0, length),
                    np.asarray(start, dtype=float), method='DOP853', rtol=1e-12, atol=1e-13,
                    dense_output=dense)
    if not sol.success:
        raise GaitError(f'integral curve from {np.round(start, 6).tolist()} failed: '
                        f'{sol.message}')
    end = sol.y[:, -1].copy()
    if not dense:
        return Leg(np.zeros((2, 1)), length, np.asarray(start, dtype=float), end)
    from numpy.polynomial import chebyshev as cheb

    k = np.arange(n + 1)
    x = -np.cos(np.pi * k / n)              # Chebyshev points of the second kind
    pts = sol.sol(0.5 * (x + 1.0) * length)
    coef = np.array([cheb.chebfit(x, pts[i], n) for i in range(2)])
    return Leg(coef, length, np.asarray(start, dtype=float), end)


def kinematic_loop(model: Any, start: Sequence[float], hints: Sequence[Sequence[float]],
                   lengths: Sequence[float], *, steps: int = 64) -> list[Leg]:
    """
    Return the legs of one closed loop of rho = 0 integral curves from ``start``.

    :param model: a CompiledModel of a mixed system (l - k = 1, m = 2).
    :param start: the first corner.
    :param hints: one direction hint per leg (the null direction closest to it is taken).
    :param lengths: arclengths of all legs but the last two (those close the loop).
    :param steps: Chebyshev degree per leg.
    :returns: the legs.
    :raises GaitError: if the loop cannot be closed.
    """
    from scipy.optimize import fsolve

    p0 = np.asarray(start, dtype=float)
    hints_a = [np.asarray(h, dtype=float) for h in hints]
    if len(hints_a) != len(lengths) + 2:
        raise GaitError(f'a loop needs len(hints) = len(lengths) + 2, got {len(hints_a)} and '
                        f'{len(lengths)}.')
    sigma = _sigma_fn(model)
    fixed: list[Leg] = []
    p = p0
    for hint, length in zip(hints_a[:-2], lengths, strict=True):
        leg = _integrate_leg(model, p, hint, length, steps, sigma)
        fixed.append(leg)
        p = leg.end

    def tail(x: np.ndarray, dense: bool = False) -> tuple[np.ndarray, list[Leg]]:
        a = _integrate_leg(model, p, hints_a[-2], abs(x[0]), steps, sigma, dense=dense)
        b = _integrate_leg(model, a.end, hints_a[-1], abs(x[1]), steps, sigma,
                           dense=dense)
        return b.end - p0, [a, b]

    guess = np.linalg.solve(np.column_stack([hints_a[-2] / np.linalg.norm(hints_a[-2]),
                                             hints_a[-1] / np.linalg.norm(hints_a[-1])]),
                            p0 - p)
    # The step tolerance matches the legs' integration (rtol 1e-12): a finer one cannot be met
    # once the gap is at rounding level, and fsolve then warned "not making good progress"
    # (PK_phi3 at every planner start). Whether the loop closes is the gap's call, below.
    x, _, _, note = fsolve(lambda v: tail(v)[0], np.abs(guess), xtol=1e-12,
                           full_output=True)
    gap, legs = tail(x, dense=True)
    if np.linalg.norm(gap) > 1e-9:
        raise GaitError(f'the rho = 0 loop from {p0.tolist()} does not close (gap '
                        f'{np.linalg.norm(gap):.3g}; {" ".join(str(note).split())}).')
    return fixed + legs


#: One loop: (start corner, direction hint per leg, lengths of all legs but the last two).
LoopSpec = tuple[tuple[float, float], tuple[tuple[float, float], ...], tuple[float, ...]]


@dataclass(frozen=True, kw_only=True)
class KinematicGait(Gait):
    """
    A closed chain of rho = 0 integral-curve legs (see :func:`kinematic_loop`).

    Either ``legs`` are given, or ``system_id`` (with ``parameter_set``) and ``loops``: then
    the legs are integrated on first use with the system's model.

    :param legs: the legs, consecutive (each starts where the previous ends).
    :param system_id: catalog id of the model that defines the rho = 0 directions.
    :param parameter_set: the model's parameter set.
    :param loops: loop specifications (start, hints, lengths), traversed in order.
    """

    legs: tuple[Leg, ...] = field(default=(), compare=False)
    system_id: str = ''
    parameter_set: str | None = None
    loops: tuple[LoopSpec, ...] = ()

    def __post_init__(self) -> None:
        """Check the specification (the legs are checked when built)."""
        if not self.legs and not (self.system_id and self.loops):
            raise GaitError('a kinematic gait needs legs, or a system_id and loops.')
        super().__post_init__()

    @cached_property
    def _legs(self) -> tuple[Leg, ...]:
        legs = self.legs
        if not legs:
            from gait_mechanics.model import load_model

            model = load_model(self.system_id, None, self.parameter_set)
            built: list[Leg] = []
            for start, hints, lengths in self.loops:
                built.extend(kinematic_loop(model, start, hints, lengths))
            legs = tuple(built)
        for k, leg in enumerate(legs):
            nxt = legs[(k + 1) % len(legs)]
            gap = float(np.linalg.norm(leg.end - nxt.start))
            if gap > 1e-9:
                raise GaitError(f'leg {k} of {self.name!r} ends {gap:.3g} away from the next.')
        return legs

    @property
    def base_dim(self) -> int:
        """Return the number of base variables m (2)."""
        return 2

    @cached_property
    def _knots(self) -> np.ndarray:
        lengths = np.array([leg.length for leg in self._legs])
        return TWO_PI * np.concatenate([[0.0], np.cumsum(lengths)]) / np.sum(lengths)

    def _raw(self, s: np.ndarray, order: int) -> np.ndarray:
        s = np.mod(np.asarray(s, dtype=float).reshape(-1), TWO_PI)
        knots = self._knots
        idx = np.clip(np.searchsorted(knots, s, side='right') - 1, 0, len(self._legs) - 1)
        out = np.empty((2, s.size))
        for k, leg in enumerate(self._legs):
            sel = idx == k
            if not np.any(sel):
                continue
            dur = knots[k + 1] - knots[k]
            u = (s[sel] - knots[k]) / dur
            L = leg.length
            sig = L * smooth_step(u, 0)
            if order == 0:
                out[:, sel] = leg.curve(sig, 0)
                continue
            sd = L * smooth_step(u, 1) / dur
            if order == 1:
                out[:, sel] = leg.curve(sig, 1) * sd
            else:
                sdd = L * smooth_step(u, 2) / dur ** 2
                out[:, sel] = leg.curve(sig, 2) * sd ** 2 + leg.curve(sig, 1) * sdd
        return out

    def _raw_all(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = np.mod(np.asarray(s, dtype=float).reshape(-1), TWO_PI)
        if s.size != 1:
            return super()._raw_all(s)
        knots = self._knots
        k = int(np.clip(np.searchsorted(knots, s[0], side='right') - 1, 0, len(self._legs) - 1))
        leg = self._legs[k]
        dur = knots[k + 1] - knots[k]
        u = (s - knots[k]) / dur
        L = leg.length
        sig = L * smooth_step(u, 0)
        sd = L * smooth_step(u, 1) / dur
        sdd = L * smooth_step(u, 2) / dur ** 2
        c0, c1, c2 = (leg.curve(sig, o) for o in range(3))
        return c0, c1 * sd, c2 * sd ** 2 + c1 * sdd

    def _raw_breaks(self) -> tuple[float, ...]:
        return tuple(float(b) for b in self._knots[:-1])
