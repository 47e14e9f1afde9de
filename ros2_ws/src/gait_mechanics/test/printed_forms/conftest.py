"""
Shared fixtures of the printed-closed-form tests (one test module per catalog system).

The reference closed forms themselves are typed from the dissertation (with the corrections of
docs/errata.md) inside each test module; this file only provides the machinery to
derive each system once per session and to evaluate the derived sympy objects numerically.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import functools
from typing import Any

import numpy as np
import pytest
import sympy as sp

#: Random shapes per comparison (the issue asks for 50).
N_SHAPES = 50
#: Relative error bound of every numeric comparison with a printed form.
REL_TOL = 1e-10


@functools.cache
def _reduced(system_id: str) -> Any:
    from gait_mechanics.catalog import get_description
    from gait_mechanics.reduction import reduce
    return reduce(get_description(system_id))


@functools.cache
def _compiled(system_id: str, params: tuple[tuple[str, float], ...] | None,
              parameter_set: str | None) -> Any:
    from gait_mechanics.model import load_model
    return load_model(system_id, dict(params) if params is not None else None,
                      parameter_set=parameter_set)


class SymbolicEvaluator:
    """Evaluate sympy expressions in the base and parameter symbols of one system."""

    def __init__(self, base: Sequence[sp.Symbol], parameters: Sequence[sp.Symbol]) -> None:
        """Remember the argument symbols ``base + parameters``."""
        self.base = tuple(base)
        self.parameters = tuple(parameters)
        self._cache: dict[int, tuple[Any, Callable[..., Any]]] = {}

    def __call__(self, expr: Any, r: Sequence[float], params: dict[str, float]) -> np.ndarray:
        """Return ``expr`` (scalar or Matrix) at shape ``r`` and parameter values ``params``."""
        key = id(expr)
        if key not in self._cache:
            fn = sp.lambdify(self.base + self.parameters, expr, 'numpy')
            self._cache[key] = (expr, fn)
        fn = self._cache[key][1]
        values = [params[p.name] for p in self.parameters]
        return np.asarray(fn(*r, *values), dtype=float)


def rel_error(actual: Any, expected: Any) -> float:
    """Return max |actual - expected| / max |expected| (absolute if expected is all zero)."""
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, (actual.shape, expected.shape)
    scale = float(np.max(np.abs(expected))) if expected.size else 0.0
    err = float(np.max(np.abs(actual - expected))) if expected.size else 0.0
    return err / scale if scale > 0 else err


def parallel_error(u: Any, v: Any) -> float:
    """Return the sine of the angle between two vectors (0 when parallel)."""
    u = np.ravel(np.asarray(u, dtype=float))
    v = np.ravel(np.asarray(v, dtype=float))
    v_hat = v / np.linalg.norm(v)
    return float(np.linalg.norm(u - (u @ v_hat) * v_hat) / np.linalg.norm(u))


def random_shapes(rng: np.random.Generator, m: int, *, count: int = N_SHAPES,
                  low: float = -np.pi, high: float = np.pi,
                  keep: Callable[[np.ndarray], bool] | None = None) -> np.ndarray:
    """Return ``count`` random shapes (rows) in ``[low, high]^m`` accepted by ``keep``."""
    out: list[np.ndarray] = []
    while len(out) < count:
        r = rng.uniform(low, high, m)
        if keep is None or keep(r):
            out.append(r)
    return np.array(out)


#: Parameter draw of a test module: rng -> parameter values by name.
ParamsFn = Callable[[np.random.Generator], dict[str, float]]
#: A printed closed form at shape r (a row of random_shapes) and parameter values p.
PrintedFn = Callable[[np.ndarray, dict[str, float]], Any]


class PrintedChecks:
    """
    The comparisons the mixed/dynamic modules (Trikke, snakeboards) share.

    Each draws ``rng = default_rng(seed)``, then the random shapes (rows of
    :func:`random_shapes`, m = the system's base dimension, filtered by ``keep``), then one
    parameter set per shape with ``params(rng)``, and returns the worst error; the test module
    asserts it against :data:`REL_TOL`.
    """

    def __init__(self, reduced: Callable[[str], Any],
                 evaluator: Callable[[Any], SymbolicEvaluator]) -> None:
        """Remember the session's memoised reduce and evaluator factory."""
        self._reduced = reduced
        self._evaluator = evaluator

    def _draw(self, system_id: str, seed: int, keep: Callable[[np.ndarray], bool] | None
              ) -> tuple[Any, SymbolicEvaluator, np.random.Generator, np.ndarray]:
        rm = self._reduced(system_id)
        rng = np.random.default_rng(seed)
        return rm, self._evaluator(rm), rng, random_shapes(rng, rm.m, keep=keep)

    def mass_blocks(self, system_id: str, seed: int, params: ParamsFn, printed: PrintedFn,
                    keep: Callable[[np.ndarray], bool] | None = None) -> float:
        """Return the worst rel_error of the derived I, IA and m against ``printed`` (3 blocks)."""
        rm, ev, rng, shapes = self._draw(system_id, seed, keep)
        worst = 0.0
        for r in shapes:
            p = params(rng)
            expected = printed(r, p)
            for blk, exp in zip((rm.I, rm.IA, rm.m_matrix), expected, strict=True):
                worst = max(worst, rel_error(ev(blk, r, p), exp))
        return worst

    def constraint_rows(self, system_id: str, seed: int, params: ParamsFn, printed: PrintedFn,
                        keep: Callable[[np.ndarray], bool] | None = None) -> float:
        """
        Return the worst parallel_error of each derived row [omega_xi, omega_r] and its print.

        ``printed(r, p)`` returns the printed (xi block, r block) of the rows; every row is
        compared (the printed rows are normalised differently, hence parallelism).
        """
        rm, ev, rng, shapes = self._draw(system_id, seed, keep)
        worst = 0.0
        for r in shapes:
            p = params(rng)
            derived = np.hstack([ev(rm.omega_xi, r, p), ev(rm.omega_r, r, p)])
            rows = np.hstack(printed(r, p))
            for i in range(rm.k):
                worst = max(worst, parallel_error(derived[i], rows[i]))
        return worst

    def momentum(self, system_id: str, seed: int, params: ParamsFn, printed_omega: PrintedFn,
                 printed_momentum: PrintedFn,
                 keep: Callable[[np.ndarray], bool] | None = None) -> tuple[float, float]:
        """
        Return the worst rel_errors of Omega and of p's coefficients Omega [I, IA].

        :returns: (worst error of Omega, worst error of the momentum coefficients).
        """
        rm, ev, rng, shapes = self._draw(system_id, seed, keep)
        worst_omega = worst_p = 0.0
        for r in shapes:
            p = params(rng)
            Om = ev(rm.Omega, r, p).reshape(1, rm.l)
            worst_omega = max(worst_omega, rel_error(Om[0], printed_omega(r, p)))
            coeffs = np.hstack([Om @ ev(rm.I, r, p), Om @ ev(rm.IA, r, p)]).ravel()
            worst_p = max(worst_p, rel_error(coeffs, printed_momentum(r, p)))
        return worst_omega, worst_p


@pytest.fixture(scope='session')
def reduced(request: pytest.FixtureRequest) -> Callable[[str], Any]:
    """
    Return a memoised reduce: the symbolic ReducedModel of a system id, once per session.

    The package-level ``derived`` fixture (../conftest.py) is reused when present, so the
    unit tests and these tests derive each system only once per session.
    """
    try:
        return request.getfixturevalue('derived')
    except pytest.FixtureLookupError:
        return _reduced


@pytest.fixture(scope='session')
def compiled() -> Callable[..., Any]:
    """Return a memoised load_model: ``get(system_id, params=None, parameter_set=None)``."""

    def get(system_id: str, params: dict[str, float] | None = None,
            parameter_set: str | None = None) -> Any:
        key = tuple(sorted(params.items())) if params is not None else None
        return _compiled(system_id, key, parameter_set)

    return get


@pytest.fixture(scope='session')
def evaluator() -> Callable[[Any], SymbolicEvaluator]:
    """Return a factory of SymbolicEvaluator objects, one per reduced model."""
    cache: dict[int, SymbolicEvaluator] = {}

    def get(model: Any) -> SymbolicEvaluator:
        if id(model) not in cache:
            cache[id(model)] = SymbolicEvaluator(model.base, model.parameters)
        return cache[id(model)]

    return get


@pytest.fixture(scope='session')
def tools() -> Any:
    """Return the comparison helpers (rel_error, parallel_error, random_shapes, constants)."""

    class Tools:
        rel_error = staticmethod(rel_error)
        parallel_error = staticmethod(parallel_error)
        random_shapes = staticmethod(random_shapes)
        N_SHAPES = N_SHAPES
        REL_TOL = REL_TOL

    return Tools


@pytest.fixture(scope='session')
def checks(reduced: Callable[[str], Any],
           evaluator: Callable[[Any], SymbolicEvaluator]) -> PrintedChecks:
    """Return the shared printed-form comparisons (:class:`PrintedChecks`)."""
    return PrintedChecks(reduced, evaluator)
