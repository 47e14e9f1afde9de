"""
Compiled models: fast numpy evaluators of a system's reduced equations.

:func:`load_model` returns a :class:`CompiledModel` for a catalog system.  The first call
derives the reduced equations (:func:`gait_mechanics.reduction.reduce`), generates numpy source
(:mod:`gait_mechanics.codegen`) and stores it in the on-disk cache (:mod:`gait_mechanics.cache`);
later calls, in this or another process, load the generated module without importing sympy.
Models are also cached in memory per (system, cache directory).

Evaluators take ``r`` of shape (m,) or (m, ...) (a grid) and return arrays whose trailing
axes are the grid shape.  At a singular shape (where det I, det omega_xi or det S of eq. 4.7
vanishes, see :meth:`CompiledModel.singular_value`) the rational evaluators raise
:class:`ModelError` (``on_singular='raise'``, the default) or return NaN exactly there when
asked to (``on_singular='nan'``); they never return inf or NaN silently.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
import types
from typing import Any

import numpy as np

from gait_mechanics import cache
from gait_mechanics.catalog import SYSTEM_IDS, module_path
from gait_mechanics.errors import ModelError
from gait_mechanics.lie import LieGroup, group_by_name
from gait_mechanics.parameters import resolve_parameters

__all__ = [
    'CompiledModel',
    'clear_memory_cache',
    'compile_description',
    'derive',
    'load_model',
]

_DEFAULT_TOL = 1e-9
_MEMORY: dict[tuple[str, str], types.ModuleType] = {}


@dataclass(frozen=True, eq=False)
class CompiledModel:
    """
    Numeric evaluators of one system for one set of parameter values (numpy only).

    ``system_type`` is one of 'purely_mechanical', 'principally_kinematic', 'mixed',
    'purely_dynamic' (Table 4.1) or 'viscous' (drag-dominated: xi = -A r_dot, no momentum).
    The reduced equations are ``xi = -A r_dot + Gamma_bar rho`` and
    ``rho_dot = r_dot^T Sigma r_dot`` (eqs. 5.7-5.9).
    """

    system_id: str
    title: str
    section: str
    group: LieGroup
    fiber_coordinates: tuple[str, ...]
    base_coordinates: tuple[str, ...]
    parameters: dict[str, float]
    system_type: str
    l: int  # noqa: E741 (the thesis name of the fiber dimension)
    m: int
    k: int
    has_momentum: bool
    joint_limits: tuple[tuple[float, float], ...] | None
    #: True if f is an integrating factor for these parameter values (eq. 5.7: the residual
    #: c = sigma_rp + d ln f/dr vanishes), False if rho_dot needs the (c . r_dot) rho term,
    #: None without momentum.
    integrating_factor_exact: bool | None
    meta: Mapping[str, Any] = field(repr=False)
    _module: types.ModuleType = field(repr=False)

    # -- plumbing -------------------------------------------------------------------------
    def _split(self, r: object) -> tuple[list[np.ndarray], tuple[int, ...]]:
        arr = np.asarray(r, dtype=float)
        if self.m == 1 and arr.ndim == 0:
            arr = arr[None]
        if arr.ndim == 0 or arr.shape[0] != self.m:
            raise ModelError(f'r must have {self.m} base components '
                             f'({", ".join(self.base_coordinates)}) along its first axis, got '
                             f'shape {arr.shape}.')
        if not np.all(np.isfinite(arr)):
            raise ModelError(f'r must be finite, got {np.asarray(r).tolist()!r}.')
        return [arr[i] for i in range(self.m)], arr.shape[1:]

    def _call(self, name: str, r: object) -> tuple[np.ndarray, tuple[int, ...]]:
        fn: Callable[..., np.ndarray] | None = getattr(self._module, name, None)
        if fn is None:
            raise ModelError(f'{self.system_id} ({self.system_type}) has no {name!r}.')
        rs, shape = self._split(r)
        with np.errstate(all='ignore'):
            out = fn(*rs, *_arguments(self.parameters))
        return np.asarray(out, dtype=float), shape

    def _has(self, name: str) -> bool:
        return hasattr(self._module, name)

    @property
    def has_shape_derivatives(self) -> bool:
        """Tell whether the model carries the generated shape derivatives (symbolic route)."""
        return self._has('A_jac_parts')

    def _rational(self, name: str, dims: tuple[int, ...], r: object, on_singular: str,
                  tol: float) -> np.ndarray:
        """Evaluate ``[den, norm2, *quotients]``; return the quotients off the singular set."""
        if on_singular not in ('raise', 'nan'):
            raise ModelError(f"on_singular must be 'raise' or 'nan', got {on_singular!r}.")
        parts, shape = self._call(name, r)
        den, norm2 = parts[0], parts[1]
        mask = self._mask(den, norm2, tol)
        self._check_singular(mask, r, on_singular)
        return self._finish(parts[2:].reshape(dims + shape), mask, r)

    @staticmethod
    def _mask(den: np.ndarray, norm2: np.ndarray, tol: float) -> np.ndarray:
        with np.errstate(all='ignore'):
            return ~(den * den > (tol * tol) * norm2)  # NaN (zero rows) counts as singular

    def _check_singular(self, mask: np.ndarray, r: object, on_singular: str) -> None:
        if on_singular == 'raise' and np.any(mask):
            bad = np.asarray(r, dtype=float).reshape(self.m, -1)[:, np.ravel(mask)][:, 0]
            raise ModelError(f'{self.system_id}: shape r={bad.tolist()!r} is singular (the '
                             'constraint/momentum block loses rank); use on_singular="nan" '
                             'to mask it.')

    def _finish(self, value: np.ndarray, mask: np.ndarray, r: object) -> np.ndarray:
        any_mask = bool(np.any(mask))
        if any_mask:
            value = np.where(mask, np.nan, value)
        if not np.isfinite(value).all():
            bad = ~np.isfinite(value) & ~np.broadcast_to(mask, value.shape)
            if np.any(bad):
                raise ModelError(f'{self.system_id}: non-finite value at a regular shape '
                                 f'(r={np.asarray(r).tolist()!r}); the shape is too close to '
                                 'the singular set.')
        return value

    def _plain(self, name: str, r: object, on_singular: str, tol: float) -> np.ndarray:
        if on_singular not in ('raise', 'nan'):
            raise ModelError(f"on_singular must be 'raise' or 'nan', got {on_singular!r}.")
        value, _ = self._call(name, r)
        mask = self.is_singular(r, tol=tol)
        self._check_singular(mask, r, on_singular)
        return self._finish(value, mask, r)

    # -- singular set ---------------------------------------------------------------------
    def singular_value(self, r: object) -> np.ndarray:
        """
        Return ``det(S) / prod(row norms of S)`` (in [-1, 1]), zero on the singular set.

        S is I (purely mechanical), omega_xi (principally kinematic) or
        ``[omega_xi; Omega I]`` (mixed), the matrix inverted by eqs. 4.7-4.11.
        """
        parts, shape = self._call('singular_parts', r)
        den, norm2 = parts[0], parts[1]
        with np.errstate(all='ignore'):
            out = np.where(norm2 > 0, den / np.sqrt(np.where(norm2 > 0, norm2, 1.0)), 0.0)
        return out.reshape(shape)

    def is_singular(self, r: object, tol: float = _DEFAULT_TOL) -> np.ndarray:
        """Return True where ``|singular_value(r)| <= tol``."""
        return np.abs(self.singular_value(r)) <= tol

    def singular_value_jacobian(self, r: object) -> np.ndarray:
        """
        Return d singular_value / dr, shape (m, ...) (generated d det S/dr, d norm2/dr).

        Valid off the zero rows of S (where the singular value itself is defined as 0).
        """
        parts, shape = self._call('singular_parts', r)
        jac, _ = self._call('singular_jac', r)
        den, norm2 = parts[0], parts[1]
        jac = jac.reshape((2, self.m, *shape))
        with np.errstate(all='ignore'):
            safe = np.where(norm2 > 0, norm2, 1.0)
            out = jac[0] / np.sqrt(safe) - 0.5 * den * jac[1] / safe ** 1.5
        return np.where(norm2 > 0, out, 0.0)

    # -- the reduced equations ------------------------------------------------------------
    def A(self, r: object, *, on_singular: str = 'raise',
          tol: float = _DEFAULT_TOL) -> np.ndarray:
        """Return the local (mixed) connection A, shape (l, m, ...) (eqs. 4.7-4.11)."""
        return self._rational('A_parts', (self.l, self.m), r, on_singular, tol)

    def height(self, r: object, *, on_singular: str = 'raise',
               tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """
        Return the height functions (eq. 6.6): (l, ...) for m = 2, (l, npairs, ...) for m > 2.

        ``F^i_jk = dA^i_k/dr_j - dA^i_j/dr_k`` for the pairs j < k in lexicographic order
        ((1,2), (1,3), (2,3) for m = 3).  None for m = 1.
        """
        if self.m < 2:
            return None
        npairs = self.m * (self.m - 1) // 2
        out = self._rational('height_parts', (self.l, npairs), r, on_singular, tol)
        return out[:, 0] if self.m == 2 else out

    def metric(self, r: object, *, on_singular: str = 'raise',
               tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """
        Return the dissipation metric M(r) of a viscous system, (m, m, ...), or None.

        The power dissipated along ``xi = -A r_dot`` is ``r_dot^T M(r) r_dot``.
        """
        if not self._has('metric_parts'):
            return None
        return self._rational('metric_parts', (self.m, self.m), r, on_singular, tol)

    def Gamma(self, r: object, *, on_singular: str = 'raise',
              tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """Return Gamma of eq. 4.7 (description's normalisation), (l, l-k, ...), or None."""
        if not self._has('Gamma_parts'):
            return None
        return self._rational('Gamma_parts', (self.l, self.l - self.k), r, on_singular, tol)

    def Gamma_bar(self, r: object, *, on_singular: str = 'raise',
                  tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """Return Gamma_bar = Gamma / f (eq. 5.9), shape (l, l-k, ...), or None."""
        if not self._has('Gamma_bar'):
            return None
        out = self._plain('Gamma_bar', r, on_singular, tol)
        return out[:, None]

    def gamma(self, r: object, *, on_singular: str = 'raise',
              tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """Return the gamma functions Gamma_bar^i (eq. 6.3), shape (l, ...), or None."""
        out = self.Gamma_bar(r, on_singular=on_singular, tol=tol)
        return None if out is None else out[:, 0]

    def Sigma(self, r: object, *, on_singular: str = 'raise',
              tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """Return Sigma of ``rho_dot = r_dot^T Sigma r_dot`` (eq. 5.8), (l-k, m, m, ...)."""
        if not self._has('Sigma'):
            return None
        return self._plain('Sigma', r, on_singular, tol)[None]

    def integrating_factor(self, r: object, *, on_singular: str = 'raise',
                           tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """Return f of ``rho = f p`` (eq. 5.7) for the description's Omega, or None."""
        if not self._has('integrating_factor'):
            return None
        return self._plain('integrating_factor', r, on_singular, tol)

    def sigma_rr(self, r: object, *, on_singular: str = 'raise',
                 tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """Return sigma_rr of eq. 5.4 (description's normalisation), (l-k, m, m, ...)."""
        if not self._has('sigma_rr'):
            return None
        return self._plain('sigma_rr', r, on_singular, tol)[None]

    def sigma_rp(self, r: object, *, on_singular: str = 'raise',
                 tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """Return sigma_rp of eq. 5.4 (description's normalisation), (l-k, m, ...)."""
        if not self._has('sigma_rp'):
            return None
        return self._plain('sigma_rp', r, on_singular, tol)[None]

    def Omega(self, r: object) -> np.ndarray | None:
        """Return the momentum rows (description's normalisation), shape (l-k, l, ...)."""
        if not self._has('Omega'):
            return None
        return self._call('Omega', r)[0]

    def mass_matrix(self, r: object) -> np.ndarray:
        """Return the reduced mass matrix [[I, IA], [IA^T, m]] (eq. 3.18), (l+m, l+m, ...)."""
        return self._call('mass_matrix', r)[0]

    def constraints(self, r: object) -> tuple[np.ndarray, np.ndarray] | None:
        """Return (omega_xi (k, l, ...), omega_r (k, m, ...)) of eq. 4.5, or None."""
        if not self._has('omega_xi'):
            return None
        return self._call('omega_xi', r)[0], self._call('omega_r', r)[0]

    def reconstruct(self, r: object, r_dot: object, rho: object | None = None) -> np.ndarray:
        """
        Return the body velocity ``xi = -A r_dot + Gamma_bar rho`` (eq. 5.9), (l, ...).

        :param r: shape (m, ...).
        :param r_dot: shape (m, ...).
        :param rho: scaled momentum, shape (l-k, ...) or scalar; ignored without momentum.
        """
        A = self.A(r)
        rd = np.asarray(r_dot, dtype=float)
        if rd.shape != np.asarray(r, dtype=float).reshape(A.shape[1:]).shape:
            raise ModelError(f'r_dot must have the shape of r, got {rd.shape}.')
        xi = -np.einsum('ij...,j...->i...', A, rd)
        if rho is not None and self.has_momentum and self._has('Gamma_bar'):
            Gb = self.Gamma_bar(r)
            rho_arr = np.asarray(rho, dtype=float)
            if rho_arr.ndim == 0 or rho_arr.shape[0] != self.l - self.k:
                rho_arr = np.broadcast_to(rho_arr, (self.l - self.k, *Gb.shape[2:]))
            xi = xi + np.einsum('ij...,j...->i...', Gb, rho_arr)
        return xi

    # -- shape derivatives (codegen's jacobian_exprs; the derivative index comes last) ------
    def A_jacobian(self, r: object, *, on_singular: str = 'raise',
                   tol: float = _DEFAULT_TOL) -> np.ndarray:
        """Return ``dA^i_j/dr_p`` of the local connection, shape (l, m, m, ...)."""
        return self._rational('A_jac_parts', (self.l, self.m, self.m), r, on_singular, tol)

    def Gamma_bar_jacobian(self, r: object, *, on_singular: str = 'raise',
                           tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """Return ``d Gamma_bar/dr_p`` (eq. 5.9), shape (l, l-k, m, ...), or None."""
        if not self._has('Gamma_bar_jac'):
            return None
        return self._plain('Gamma_bar_jac', r, on_singular, tol)[:, None]

    def Sigma_jacobian(self, r: object, *, on_singular: str = 'raise',
                       tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """Return ``d Sigma_jk/dr_p`` (eq. 5.8), shape (l-k, m, m, m, ...), or None."""
        if not self._has('Sigma_jac'):
            return None
        return self._plain('Sigma_jac', r, on_singular, tol)[None]

    def momentum_residual_jacobian(self, r: object, *, on_singular: str = 'raise',
                                   tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """Return ``d c_j/dr_p`` of :meth:`momentum_residual`, (l-k, m, m, ...), or None."""
        if not self._has('momentum_residual_jac'):
            return None
        return self._plain('momentum_residual_jac', r, on_singular, tol)[None]

    def mass_matrix_jacobian(self, r: object) -> np.ndarray:
        """Return the shape derivative of :meth:`mass_matrix`, shape (l+m, l+m, m, ...)."""
        return self._call('mass_matrix_jac', r)[0]

    def momentum_residual(self, r: object, *, on_singular: str = 'raise',
                          tol: float = _DEFAULT_TOL) -> np.ndarray | None:
        """
        Return ``c = sigma_rp + d ln f/dr``, shape (l-k, m, ...), or None without momentum.

        Zero when f is an integrating factor (eq. 5.7); in general
        ``rho_dot = r_dot^T Sigma r_dot + (c . r_dot) rho`` holds exactly.  Built from the
        regular momentum row, so it stays finite where only Omega's normalisation is singular.
        """
        if not self._has('momentum_residual'):
            return None
        return self._plain('momentum_residual', r, on_singular, tol)[None]

    def rho_dot(self, r: object, r_dot: object, rho: object | None = None) -> np.ndarray | None:
        """
        Return ``r_dot^T Sigma r_dot`` (eq. 5.8), shape (l-k, ...), or None.

        With ``rho`` given, the residual term ``(c . r_dot) rho`` of
        :meth:`momentum_residual` is added, which makes the equation exact also when f is
        not an integrating factor (``integrating_factor_exact`` False).
        """
        Sig = self.Sigma(r)
        if Sig is None:
            return None
        rd = np.asarray(r_dot, dtype=float)
        out = np.einsum('cjk...,j...,k...->c...', Sig, rd, rd)
        if rho is not None and not self.integrating_factor_exact:
            c = self.momentum_residual(r)
            out = out + np.einsum('cj...,j...->c...', c, rd) * np.asarray(rho, dtype=float)
        return out


# -- construction ---------------------------------------------------------------------------
def _meta(model: Any) -> dict[str, Any]:
    desc = model.description
    grp = group_by_name(desc.group)
    return {
        'system_id': desc.id, 'title': desc.title, 'section': desc.section,
        'group': desc.group, 'fiber_coordinates': list(grp.coordinates),
        'base_coordinates': list(desc.base_names),
        'parameters': [{'name': p.name, 'default': p.default, 'unit': p.unit,
                        'description': p.description, 'positive': p.positive}
                       for p in desc.parameters],
        'parameter_sets': {k: dict(v) for k, v in desc.parameter_sets.items()},
        'joint_limits': None if desc.joint_limits is None else [list(x)
                                                                for x in desc.joint_limits],
        'system_type': model.system_type, 'l': model.l, 'm': model.m, 'k': model.k,
        'has_momentum': model.has_momentum, 'f_method': model.f_method,
        'f_exact_at_defaults': model.f_exact,
        'notes': list(model.notes), 'description_notes': desc.notes, 'route': 'symbolic',
    }


def _cache_error(path: Path, err: OSError) -> ModelError:
    reason = err.strerror or type(err).__name__
    return ModelError(f'cannot write the model cache in {str(path.parent)!r}: {reason}; set '
                      'GAIT_PLANNER_CACHE to a writable directory.')


def _build(desc: Any, key: str, path: Path, route: str = 'auto') -> types.ModuleType:
    from gait_mechanics.numeric_route import choose_route, generate_numeric_source

    try:  # before the derivation: an unusable cache directory fails at once
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise _cache_error(path, err) from err
    if choose_route(desc, route) == 'numeric':
        source, _ = generate_numeric_source(desc, key=key)
    else:
        from gait_mechanics.codegen import generate_source
        from gait_mechanics.reduction import reduce

        reduced = reduce(desc)
        source = generate_source(reduced, key=key, meta=_meta(reduced))
    try:
        cache.store_entry(path, source)
    except OSError as err:
        raise _cache_error(path, err) from err
    cache.prune_entries(path.parent, path.stem.rsplit('-', 1)[0], path)
    module = cache.load_entry(path, key)
    if module is None:
        raise ModelError(f'could not load the generated model {str(path)!r}.')
    return module


def _arguments(values: Mapping[str, float]) -> list[np.float64]:
    """
    Return the parameter values as the generated functions' trailing arguments.

    numpy scalars, not Python floats: Python float arithmetic raises OverflowError (``L**2``
    for L = 1e300) where numpy gives inf, which the callers' finiteness checks then report.
    """
    return [np.float64(v) for v in values.values()]


def _sample_shapes(m: int) -> np.ndarray:
    """Return 64 fixed pseudo-random shapes (m, 64) for the checks at instantiation."""
    return np.random.default_rng(2024).uniform(-np.pi, np.pi, (m, 64))


def _check_range(module: types.ModuleType, m: int, values: Mapping[str, float],
                 params: Mapping[str, float] | None, parameter_set: str | None) -> None:
    """
    Refuse parameter values whose equations leave the floating-point range.

    :raises ModelError: when A is not finite (or everything is singular) at every sample
        shape, as for L = 1e300 (overflow) or 1e-300 (underflow to a zero determinant).
    """
    with np.errstate(all='ignore'):
        parts = np.asarray(module.A_parts(*_sample_shapes(m), *_arguments(values)), float)
    parts = parts.reshape(parts.shape[0], -1)
    if np.any(np.all(np.isfinite(parts), axis=0) & (parts[1] > 0) & (parts[0] != 0)):
        return
    sid = module.META['system_id']
    given = [f'{k}={float(v):g}' for k, v in (params or {}).items()]
    if parameter_set:
        given.insert(0, f'parameter set {parameter_set!r}')
    raise ModelError(f'{sid}: the parameter values ({", ".join(given) or "defaults"}) take its '
                     'equations out of the floating-point range (no shape evaluates to finite '
                     'numbers); use values of physical size.')


def _residual_vanishes(module: types.ModuleType, m: int, values: Mapping[str, float]
                       ) -> bool | None:
    """Return whether the momentum residual c vanishes at random regular shapes."""
    fn = getattr(module, 'momentum_residual', None)
    if fn is None:
        return None
    r = _sample_shapes(m)
    args = _arguments(values)
    with np.errstate(all='ignore'):
        den, norm2 = module.singular_parts(*r, *args)
        c = fn(*r, *args)
    ok = (den * den > 1e-6 * norm2) & np.all(np.isfinite(c), axis=0)
    return bool(np.all(np.abs(c[:, ok]) <= 1e-8))


def _instantiate(module: types.ModuleType, params: Mapping[str, float] | None,
                 parameter_set: str | None) -> CompiledModel:
    meta = module.META
    sid = meta['system_id']
    values = resolve_parameters(
        sid, {p['name']: p['default'] for p in meta['parameters']},
        {p['name']: p['positive'] for p in meta['parameters']},
        meta['parameter_sets'], params, parameter_set)
    _check_range(module, meta['m'], values, params, parameter_set)
    limits = meta['joint_limits']
    return CompiledModel(
        system_id=sid, title=meta['title'], section=meta['section'],
        group=group_by_name(meta['group']),
        fiber_coordinates=tuple(meta['fiber_coordinates']),
        base_coordinates=tuple(meta['base_coordinates']), parameters=values,
        system_type=meta['system_type'], l=meta['l'], m=meta['m'], k=meta['k'],
        has_momentum=meta['has_momentum'],
        joint_limits=None if limits is None else tuple(tuple(x) for x in limits),
        integrating_factor_exact=_residual_vanishes(module, meta['m'], values),
        meta=meta, _module=module)


def _resolve_dir(cache_dir: str | Path | None) -> Path:
    return Path(cache_dir) if cache_dir is not None else cache.default_cache_dir()


def load_model(system_id: str, params: Mapping[str, float] | None = None,
               parameter_set: str | None = None, *,
               cache_dir: str | Path | None = None) -> CompiledModel:
    """
    Return the compiled model of a catalog system.

    :param system_id: one of :data:`gait_mechanics.catalog.SYSTEM_IDS`.
    :param params: parameter overrides (name -> value).
    :param parameter_set: a named parameter set of the system (e.g. 'ch8_robot').
    :param cache_dir: cache directory (default :func:`gait_mechanics.cache.default_cache_dir`).
    :returns: the :class:`CompiledModel`.
    :raises ModelError: unknown system, unknown or invalid parameter, or a derivation error.
    """
    return _instantiate(_compiled_module(system_id, cache_dir), params, parameter_set)


@dataclass(frozen=True)
class ParameterFacts:
    """A system parameter as a robot file may set it."""

    name: str
    default: float
    unit: str
    positive: bool


@dataclass(frozen=True)
class SystemFacts:
    """What a robot file is checked against: a system's base variables and parameters."""

    id: str
    base_names: tuple[str, ...]
    parameters: tuple[ParameterFacts, ...]
    parameter_sets: Mapping[str, Mapping[str, float]]


def system_facts(system_id: str, *, cache_dir: str | Path | None = None) -> SystemFacts:
    """
    Return a catalog system's base variables, parameters and parameter sets.

    Read from the compiled model's metadata, so that a warm cache answers without sympy (the
    serial bridge and the executor validate their robot file with this).

    :raises ModelError: unknown system, or a derivation error on a cold cache.
    """
    meta = _compiled_module(system_id, cache_dir).META
    return SystemFacts(
        id=meta['system_id'], base_names=tuple(meta['base_coordinates']),
        parameters=tuple(ParameterFacts(p['name'], p['default'], p['unit'], p['positive'])
                         for p in meta['parameters']),
        parameter_sets={k: dict(v) for k, v in meta['parameter_sets'].items()})


def _compiled_module(system_id: str, cache_dir: str | Path | None) -> types.ModuleType:
    """Return the compiled module of a catalog system (memory, then disk, then derived)."""
    if system_id not in SYSTEM_IDS:
        raise ModelError(f'unknown system {system_id!r}; known systems: '
                         f'{", ".join(SYSTEM_IDS)}.')
    src = module_path(system_id)
    if not src.is_file():
        raise ModelError(f'system {system_id!r} has no catalog module yet.')
    directory = _resolve_dir(cache_dir)
    key = cache.catalog_key(system_id, src)
    mem_key = (str(directory), key)
    module = _MEMORY.get(mem_key)
    if module is None:
        path = cache.entry_path(directory, system_id, key)
        module = cache.load_entry(path, key)
        if module is None:
            from gait_mechanics.catalog import get_description

            module = _build(get_description(system_id), key, path)
        _MEMORY[mem_key] = module
    return module


def compile_description(description: Any, params: Mapping[str, float] | None = None,
                        parameter_set: str | None = None, *,
                        cache_dir: str | Path | None = None,
                        route: str = 'auto') -> CompiledModel:
    """
    Return the compiled model of any :class:`~gait_mechanics.description.SystemDescription`.

    The cache key is the description's srepr fingerprint (plus the code version and the
    route).

    :param route: 'symbolic', 'numeric' or 'auto'
        (:func:`gait_mechanics.numeric_route.choose_route`).
    """
    directory = _resolve_dir(cache_dir)
    key = cache.description_key(description.fingerprint(), route)
    mem_key = (str(directory), key)
    module = _MEMORY.get(mem_key)
    if module is None:
        suffix = '' if route == 'auto' else f'-{route}'
        path = cache.entry_path(directory, f'desc-{description.id}{suffix}', key)
        module = cache.load_entry(path, key) or _build(description, key, path, route)
        _MEMORY[mem_key] = module
    return _instantiate(module, params, parameter_set)


def derive(system_id: str) -> Any:
    """Return the symbolic :class:`~gait_mechanics.reduction.ReducedModel` of a catalog system."""
    from gait_mechanics.catalog import get_description
    from gait_mechanics.reduction import reduce

    return reduce(get_description(system_id))


def clear_memory_cache() -> None:
    """Forget the compiled modules held in memory (the disk cache is kept)."""
    _MEMORY.clear()
