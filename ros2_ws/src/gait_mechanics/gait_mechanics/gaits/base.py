"""
Gaits: closed curves in the base space traversed in time (Chapter 6).

Every gait is a frozen record with the common transformation fields ``scale``, ``offset``,
``phase`` and ``period``. A gait's *raw curve* c(s) is defined for the cycle phase
s in [0, 2*pi) (one cycle); the gait the robot follows is::

    s(t) = 2*pi*t/period + phase
    r(t) = center + scale*(c(s) - center) + offset

where ``center`` is the cycle mean of c (so ``scale`` changes the amplitude without moving
the gait) and ``period`` is the duration of one cycle in seconds (2*pi by default, the
thesis' t). ``r``, ``r_dot`` and ``r_ddot`` are exact: each representation supplies the raw
curve and its first two derivatives in s in closed form.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
import math
from typing import Any

import numpy as np

from gait_mechanics.errors import GaitError
from gait_mechanics.expr import compile_expression, CompiledExpression
from gait_mechanics.timing import MAX_PERIOD, MIN_PERIOD

__all__ = [
    'CLOSURE_TOL',
    'MAX_PERIOD',
    'MIN_PERIOD',
    'ExpressionGait',
    'FourierGait',
    'Gait',
    'check_period',
]

TWO_PI = 2.0 * math.pi
#: Largest gap |c(2*pi) - c(0)| a gait may have and still count as closed.
CLOSURE_TOL = 1e-9


def check_period(value: float, name: str = 'period') -> float:
    """Return ``value`` as a float if it is a period in [MIN_PERIOD, MAX_PERIOD] seconds."""
    period = float(value)
    if not MIN_PERIOD <= period <= MAX_PERIOD:  # also refuses NaN
        raise GaitError(f'{name} must be in [{MIN_PERIOD:g}, {MAX_PERIOD:g}] seconds, got '
                        f'{value!r}.')
    return period


@dataclass(frozen=True, kw_only=True)
class Gait:
    """
    Base record of all gait representations.

    :param name: a short identifier (``'phi1'``).
    :param description: one line for people.
    :param scale: amplitude factor about the cycle mean (1 = as defined).
    :param offset: added to every base variable (empty = no offset).
    :param phase: added to the cycle phase s (radians; shifts the start point).
    :param period: seconds per cycle (2*pi = the thesis' time t).
    """

    name: str = 'gait'
    description: str = ''
    scale: float = 1.0
    offset: tuple[float, ...] = ()
    phase: float = 0.0
    period: float = TWO_PI

    def __post_init__(self) -> None:
        """Validate the common fields."""
        check_period(self.period)
        if not math.isfinite(float(self.scale)):
            raise GaitError(f'scale must be finite, got {self.scale!r}.')
        if not math.isfinite(float(self.phase)):
            raise GaitError(f'phase must be finite, got {self.phase!r}.')
        if self.offset and len(self.offset) != self.base_dim:
            raise GaitError(
                f'offset must have {self.base_dim} entries (one per base variable), '
                f'got {len(self.offset)}.')

    # --- what a representation provides -------------------------------------------------
    @property
    def base_dim(self) -> int:
        """Return the number of base variables m."""
        raise NotImplementedError

    def _raw(self, s: np.ndarray, order: int) -> np.ndarray:
        """Return the raw curve (order 0) or its s-derivative (1, 2), shape (m, N)."""
        raise NotImplementedError

    def _raw_breaks(self) -> tuple[float, ...]:
        """Return the phases in [0, 2*pi) where the raw curve is not smooth."""
        return ()

    # --- derived ------------------------------------------------------------------------
    @cached_property
    def center(self) -> np.ndarray:
        """Return the cycle mean of the raw curve, shape (m,)."""
        s = np.linspace(0.0, TWO_PI, 1024, endpoint=False)
        return np.mean(self._raw(s, 0), axis=1)

    @property
    def omega(self) -> float:
        """Return the cycle frequency 2*pi/period in rad/s."""
        return TWO_PI / float(self.period)

    def phase_of(self, t: np.ndarray | float) -> np.ndarray:
        """Return the cycle phase s in [0, 2*pi) at times t (seconds)."""
        return np.mod(self.omega * np.asarray(t, dtype=float) + float(self.phase), TWO_PI)

    def _eval(self, t: np.ndarray | float, order: int) -> np.ndarray:
        tt = np.asarray(t, dtype=float)
        flat = tt.reshape(-1)
        raw = np.asarray(self._raw(self.phase_of(flat), order), dtype=float)
        raw = raw.reshape(self.base_dim, flat.size)
        if order == 0:
            c = self.center[:, None]
            out = c + float(self.scale) * (raw - c)
            if self.offset:
                out = out + np.asarray(self.offset, dtype=float)[:, None]
        else:
            out = float(self.scale) * self.omega ** order * raw
        return out.reshape((self.base_dim, *tt.shape))

    def _raw_all(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the raw curve and its first two s-derivatives, each (m, N)."""
        return self._raw(s, 0), self._raw(s, 1), self._raw(s, 2)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Return ``(r, r_dot, r_ddot)`` at one time t (seconds), each of shape (m,).

        Faster than three separate calls (one phase computation, one evaluation).
        """
        s = np.array([self.omega * float(t) + float(self.phase)]) % TWO_PI
        raw0, raw1, raw2 = self._raw_all(s)
        sc, w = float(self.scale), self.omega
        c = self.center
        r = c + sc * (np.asarray(raw0, dtype=float).reshape(-1) - c)
        if self.offset:
            r = r + np.asarray(self.offset, dtype=float)
        return (r, sc * w * np.asarray(raw1, dtype=float).reshape(-1),
                sc * w * w * np.asarray(raw2, dtype=float).reshape(-1))

    def r(self, t: np.ndarray | float) -> np.ndarray:
        """Return the shape at times t (seconds), shape (m, *t.shape)."""
        return self._eval(t, 0)

    def r_dot(self, t: np.ndarray | float) -> np.ndarray:
        """Return the exact shape velocity dr/dt, shape (m, *t.shape)."""
        return self._eval(t, 1)

    def r_ddot(self, t: np.ndarray | float) -> np.ndarray:
        """Return the exact shape acceleration d^2r/dt^2, shape (m, *t.shape)."""
        return self._eval(t, 2)

    def breakpoints(self, cycles: int = 1) -> np.ndarray:
        """
        Return the times (seconds) in [0, cycles*period] where r is not smooth.

        Cycle boundaries are always included, so an integrator can restart there.

        :param cycles: number of cycles.
        :returns: sorted unique times, first 0 and last cycles*period.
        """
        breaks = [0.0]
        per = float(self.period)
        for k in range(int(cycles)):
            for b in self._raw_breaks():
                tb = (np.mod(b - float(self.phase), TWO_PI)) / self.omega
                breaks.append(k * per + tb)
            breaks.append((k + 1) * per)
        end = cycles * per
        arr = np.sort(np.clip(np.asarray(breaks, dtype=float), 0.0, end))
        keep = np.concatenate([[True], np.diff(arr) > 1e-12 * max(1.0, end)])
        arr = arr[keep]
        arr[-1] = end
        return arr

    def closure_gap(self) -> float:
        """Return |c(2*pi) - c(0)| of the raw curve (0 for a closed gait)."""
        ends = self._raw_unwrapped(np.array([0.0, TWO_PI]))
        return float(np.linalg.norm(ends[:, 1] - ends[:, 0]))

    def _raw_unwrapped(self, s: np.ndarray) -> np.ndarray:
        """Evaluate the raw curve without reducing s modulo 2*pi (for the closure check)."""
        return self._raw(s, 0)

    def check_closed(self, tol: float = CLOSURE_TOL) -> None:
        """
        Raise unless the gait is a closed curve.

        :param tol: largest accepted gap.
        :raises GaitError: naming the gait and the gap.
        """
        gap = self.closure_gap()
        if not gap <= tol:
            start = self._raw_unwrapped(np.array([0.0]))[:, 0]
            end = self._raw_unwrapped(np.array([TWO_PI]))[:, 0]
            raise GaitError(
                f'gait {self.name!r} does not close: r(0) = {np.round(start, 9).tolist()}, '
                f'r(2*pi) = {np.round(end, 9).tolist()}, gap {gap:.3g} > {tol:.1g}.')

    def with_(self, **changes: object) -> Gait:
        """Return a copy with fields changed (``scale``, ``offset``, ``phase``, ``period``)."""
        return replace(self, **changes)

    def reversed(self) -> Gait:
        """Return the same curve traversed backwards (s -> -s)."""
        return _Reversed(name=f'{self.name}_reversed', description=self.description,
                         inner=self, period=self.period)

    def sample(self, n: int = 200, cycles: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(t, r)`` at n points per cycle (t with endpoint)."""
        t = np.linspace(0.0, cycles * float(self.period), n * cycles + 1)
        return t, self.r(t)


@dataclass(frozen=True, kw_only=True)
class _Reversed(Gait):
    """A gait traversed backwards: r_rev(t) = r(period - t)."""

    inner: Gait = field(default=None)  # type: ignore[assignment]

    @property
    def base_dim(self) -> int:
        """Return the number of base variables m."""
        return self.inner.base_dim

    def _raw(self, s: np.ndarray, order: int) -> np.ndarray:
        s_in = np.mod(-np.asarray(s, dtype=float), TWO_PI)
        # Evaluate the inner gait as it is seen (its own scale/offset/phase), in phase units.
        t_in = s_in / self.inner.omega
        return (-1.0) ** order * self.inner._eval(t_in, order) / self.inner.omega ** order

    def _raw_breaks(self) -> tuple[float, ...]:
        return tuple(float(np.mod(-(b * self.inner.omega), TWO_PI))
                     for b in self.inner.breakpoints(1)[:-1])

    def closure_gap(self) -> float:
        """Return the closure gap of the inner gait."""
        return self.inner.closure_gap()


@dataclass(frozen=True, kw_only=True)
class ExpressionGait(Gait):
    """
    A gait given by one expression in t per base variable (t in [0, 2*pi) per cycle).

    :param expressions: the expressions, in base-variable order, in the grammar of
        :mod:`gait_mechanics.expr`.
    :param values: parameter values the expressions may use by name.
    """

    expressions: tuple[str, ...] = ()
    values: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        """Parse and check every expression."""
        if not self.expressions:
            raise GaitError('an expression gait needs at least one expression.')
        _ = self._compiled
        super().__post_init__()

    @cached_property
    def _compiled(self) -> tuple[CompiledExpression, ...]:
        values = dict(self.values)
        return tuple(compile_expression(e, values) for e in self.expressions)

    @property
    def base_dim(self) -> int:
        """Return the number of base variables m."""
        return len(self.expressions)

    def _raw(self, s: np.ndarray, order: int) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        return np.stack([c(s, order) for c in self._compiled])

    @cached_property
    def _all_fn(self) -> Any:
        from gait_mechanics.expr import T
        import sympy as sp
        exprs = [c.derivatives[k] for k in range(3) for c in self._compiled]
        # A sympy tree built by the whitelist parser, printed to numpy code (no user text).
        return sp.lambdify(T, exprs, modules='numpy', cse=True)

    def _raw_all(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        m = self.base_dim
        with np.errstate(all='ignore'):
            vals = self._all_fn(float(np.asarray(s).reshape(-1)[0])) if np.size(s) == 1 \
                else None
        if vals is None:
            return super()._raw_all(s)
        arr = np.asarray(vals, dtype=float)
        return arr[:m], arr[m:2 * m], arr[2 * m:]

    def _raw_breaks(self) -> tuple[float, ...]:
        return (0.0,)


@dataclass(frozen=True, kw_only=True)
class FourierGait(Gait):
    """
    A gait as a finite Fourier series r_i(s) = a0_i + sum_k a_ik cos(k s) + b_ik sin(k s).

    :param a0: constant terms, one per base variable.
    :param a: cosine coefficients, ``a[i][k-1]`` for harmonic k.
    :param b: sine coefficients, same layout.
    """

    a0: tuple[float, ...] = ()
    a: tuple[tuple[float, ...], ...] = ()
    b: tuple[tuple[float, ...], ...] = ()

    def __post_init__(self) -> None:
        """Validate the coefficient layout."""
        m = len(self.a0)
        if m == 0:
            raise GaitError('a Fourier gait needs a0 with one entry per base variable.')
        for label, coef in (('a', self.a), ('b', self.b)):
            if len(coef) not in (0, m):
                raise GaitError(f'{label} must have {m} rows, got {len(coef)}.')
            flat = [float(v) for row in coef for v in row]
            if not np.all(np.isfinite(flat)):
                raise GaitError(f'{label} must be finite, got {coef!r}.')
        super().__post_init__()

    @property
    def base_dim(self) -> int:
        """Return the number of base variables m."""
        return len(self.a0)

    def _coeffs(self) -> tuple[np.ndarray, np.ndarray]:
        m = self.base_dim
        k = max([len(row) for row in (*self.a, *self.b)] or [0])
        a = np.zeros((m, k))
        b = np.zeros((m, k))
        for i, row in enumerate(self.a):
            a[i, :len(row)] = row
        for i, row in enumerate(self.b):
            b[i, :len(row)] = row
        return a, b

    def _raw(self, s: np.ndarray, order: int) -> np.ndarray:
        s = np.asarray(s, dtype=float).reshape(-1)
        a, b = self._coeffs()
        k = np.arange(1, a.shape[1] + 1, dtype=float)
        ks = np.outer(k, s)
        cos, sin = np.cos(ks), np.sin(ks)
        kp = k[:, None] ** order
        if order == 0:
            out = a @ cos + b @ sin + np.asarray(self.a0, dtype=float)[:, None]
        elif order == 1:
            out = (-a) @ (kp * sin) + b @ (kp * cos)
        else:
            out = (-a) @ (kp * cos) - b @ (kp * sin)
        return out
