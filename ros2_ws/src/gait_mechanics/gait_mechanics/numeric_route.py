"""
The numeric route: a compiled model whose connection is a vectorised linear solve per shape.

The symbolic route (:func:`gait_mechanics.reduction.reduce`) inverts the matrix S of the
connection symbolically, which grows quickly with the number of links.  This route keeps only
the small symbolic objects, the blocks ``S(r)`` and ``B(r)`` of ``A = S^-1 B`` and their first
derivatives, generates numpy code for them (:mod:`gait_mechanics.codegen`), and solves the
linear systems at run time for every shape of a grid at once:

- purely mechanical (no wheels, no drag): ``S = I``, ``B = IA`` (eq. 4.11);
- principally kinematic (wheels of full rank l): ``S = omega_xi``, ``B = omega_r`` (eq. 4.9);
- viscous (drag links): ``S = I_d``, ``B = IA_d`` of the resistance matrix, and the
  dissipation metric ``M = m_d - IA_d^T A``.

The height functions (eq. 6.6) follow from ``dA/dr_j = S^-1 (dB/dr_j - dS/dr_j A)``, exact
to rounding.  Mixed systems (momentum) need the symbolic route.

:func:`choose_route` states the threshold: viscous systems and systems with more than three
base variables take this route, every other system the symbolic one.
"""

from __future__ import annotations

import pprint
from typing import Any

import sympy as sp

from gait_mechanics.description import SystemDescription
from gait_mechanics.errors import ModelError

__all__ = ['ROUTES', 'SYMBOLIC_MAX_BASE', 'choose_route', 'classify', 'generate_numeric_source']

#: The derivation routes.
ROUTES: tuple[str, ...] = ('auto', 'symbolic', 'numeric')
#: Largest number of base variables the 'auto' route derives symbolically (non-viscous).
SYMBOLIC_MAX_BASE = 3


def choose_route(description: SystemDescription, route: str = 'auto') -> str:
    """
    Return 'symbolic' or 'numeric' for ``description``.

    'auto' is numeric for a viscous system (its symbolic inverse takes about a minute already
    for three links) and for more than :data:`SYMBOLIC_MAX_BASE` base variables.
    """
    if route not in ROUTES:
        raise ModelError(f"route must be one of {', '.join(ROUTES)}, got {route!r}.")
    if route != 'auto':
        return route
    if description.viscous or len(description.base) > SYMBOLIC_MAX_BASE:
        return 'numeric'
    return 'symbolic'


def _rank(mat: sp.Matrix, symbols: tuple[sp.Symbol, ...]) -> int:
    from gait_mechanics.reduction.core import _generic_rank

    return _generic_rank(mat, symbols)


def classify(desc: SystemDescription) -> tuple[str, sp.Matrix, sp.Matrix, sp.Matrix | None,
                                               sp.Matrix]:
    """
    Return ``(system_type, S, B, m_block, mass_matrix)`` of the numeric route.

    ``m_block`` is the shape block of the resistance matrix (viscous) or None.

    :raises ModelError: for a mixed system, or constraints that leave no fiber motion free.
    """
    from gait_mechanics.reduction.kinematics import (
        constraint_rows, fiber_dim, reduced_mass_matrix, resistance_matrix)

    lfib = fiber_dim(desc.group)
    symbols = desc.base + tuple(p.symbol for p in desc.parameters)
    if desc.viscous:
        D = resistance_matrix(desc)
        S, B, mm = D[:lfib, :lfib], D[:lfib, lfib:], D[lfib:, lfib:]
        if _rank(S, symbols) < lfib:
            raise ModelError(f'system {desc.id}: the drag links do not resist every fiber '
                             'motion (the force-torque balance is singular at every shape).')
        return 'viscous', S, B, mm, D
    M = reduced_mass_matrix(desc, trig=False)
    if not desc.wheels:
        return 'purely_mechanical', M[:lfib, :lfib], M[:lfib, lfib:], None, M
    w_xi, w_r = constraint_rows(desc, trig=False)
    k = _rank(w_xi, symbols)
    if k < lfib:
        raise ModelError(f'system {desc.id}: {k} independent wheel constraints on a fiber of '
                         f'dimension {lfib} leave a momentum; the numeric route covers '
                         'principally kinematic systems only (use the symbolic route).')
    return 'principally_kinematic', w_xi, w_r, None, M


_NUMERIC_HELPERS = '''

def _grid(rs):
    shape = numpy.broadcast_shapes(*[numpy.shape(x) for x in rs])
    return [numpy.broadcast_to(numpy.asarray(x, dtype=float), shape) for x in rs], shape


def _solve(args):
    """Return (S, B, A, det, norm2, ok, shape): S (N, l, l), A = S^-1 B (N, l, m)."""
    rs, shape = _grid(args[:M])
    n = int(numpy.prod(shape, dtype=int))
    sb = _SB(*[x.reshape(n) for x in rs], *args[M:]).reshape(L * L + L * M, n)
    S = numpy.moveaxis(sb[:L * L].reshape(L, L, n), -1, 0)
    B = numpy.moveaxis(sb[L * L:].reshape(L, M, n), -1, 0)
    with numpy.errstate(all='ignore'):
        det = numpy.linalg.det(S) if n else numpy.zeros(0)
        norm2 = numpy.prod(numpy.sum(S * S, axis=2), axis=1)
        ok = numpy.isfinite(det) & numpy.isfinite(norm2) & (det * det > 1e-28 * norm2)
    A = numpy.full((n, L, M), numpy.nan)
    if numpy.any(ok):
        A[ok] = numpy.linalg.solve(S[ok], B[ok])
    return S, B, A, det, norm2, ok, shape, rs, n


def singular_parts(*args):
    _, _, _, det, norm2, _, shape, _, _ = _solve(args)
    return numpy.stack([det, norm2]).reshape((2,) + tuple(shape))


def A_parts(*args):
    _, _, A, det, norm2, _, shape, _, n = _solve(args)
    out = numpy.concatenate([det[None], norm2[None], A.reshape(n, L * M).T])
    return out.reshape((2 + L * M,) + tuple(shape))


def height_parts(*args):
    S, _, A, det, norm2, ok, shape, rs, n = _solve(args)
    d = _dSB(*[x.reshape(n) for x in rs], *args[M:]).reshape(M, L * L + L * M, n)
    dS = numpy.moveaxis(d[:, :L * L].reshape(M, L, L, n), -1, 1)  # (M, n, L, L)
    dB = numpy.moveaxis(d[:, L * L:].reshape(M, L, M, n), -1, 1)  # (M, n, L, M)
    dA = numpy.full((M, n, L, M), numpy.nan)
    for j in range(M):
        if numpy.any(ok):
            rhs = dB[j][ok] - numpy.matmul(dS[j][ok], A[ok])
            dA[j][ok] = numpy.linalg.solve(S[ok], rhs)
    cols = []
    for j, k in PAIRS:
        cols.append(dA[j][:, :, k] - dA[k][:, :, j])  # F^i_jk = dA^i_k/dr_j - dA^i_j/dr_k
    H = numpy.stack(cols, axis=2) if cols else numpy.zeros((n, L, 0))
    out = numpy.concatenate([det[None], norm2[None], H.reshape(n, L * len(PAIRS)).T])
    return out.reshape((2 + L * len(PAIRS),) + tuple(shape))


def metric_parts(*args):
    _, B, A, det, norm2, _, shape, rs, n = _solve(args)
    mm = numpy.moveaxis(_MM(*[x.reshape(n) for x in rs], *args[M:]).reshape(M, M, n), -1, 0)
    metric = mm - numpy.matmul(numpy.swapaxes(B, 1, 2), A)
    out = numpy.concatenate([det[None], norm2[None], metric.reshape(n, M * M).T])
    return out.reshape((2 + M * M,) + tuple(shape))
'''


def generate_numeric_source(desc: SystemDescription, *, key: str,
                            meta_extra: dict[str, Any] | None = None) -> tuple[str, str]:
    """
    Return ``(source, system_type)`` of the numeric-route module of ``desc``.

    The module has the evaluators ``singular_parts``, ``A_parts``, ``height_parts`` (m >= 2),
    ``mass_matrix`` (the resistance matrix for a viscous system), ``omega_xi``/``omega_r``
    (wheels) and ``metric_parts`` (viscous), with the layout of the symbolic route's.
    """
    from gait_mechanics.codegen import _function_source, _HEADER
    from gait_mechanics.lie import group_by_name
    from gait_mechanics.reduction.core import base_pairs
    from gait_mechanics.reduction.kinematics import constraint_rows, fiber_dim

    system_type, S, B, mm, mass = classify(desc)
    lfib, m = fiber_dim(desc.group), len(desc.base)
    args = list(desc.base) + [p.symbol for p in desc.parameters]
    arg_names = [f'r{i}' for i in range(m)] + [f'p_{p.name}' for p in desc.parameters]
    grp = group_by_name(desc.group)
    meta = {
        'system_id': desc.id, 'title': desc.title, 'section': desc.section,
        'group': desc.group, 'fiber_coordinates': list(grp.coordinates),
        'base_coordinates': list(desc.base_names),
        'parameters': [{'name': p.name, 'default': p.default, 'unit': p.unit,
                        'description': p.description, 'positive': p.positive}
                       for p in desc.parameters],
        'parameter_sets': {k: dict(v) for k, v in desc.parameter_sets.items()},
        'joint_limits': None if desc.joint_limits is None else [list(x)
                                                                for x in desc.joint_limits],
        'system_type': system_type, 'l': lfib, 'm': m,
        'k': lfib if system_type == 'principally_kinematic' else 0, 'has_momentum': False,
        'f_method': '', 'f_exact_at_defaults': False, 'route': 'numeric',
        'notes': [f'numeric route: A = S^-1 B solved per shape ({system_type})'],
        'description_notes': desc.notes,
    }
    meta.update(meta_extra or {})
    parts = [_HEADER.format(sid=desc.id, key=key, fingerprint=desc.fingerprint(),
                            meta=pprint.pformat(meta, indent=1, width=96))]
    parts.append(f'L = {lfib}\nM = {m}\nPAIRS = {base_pairs(m)!r}\n')
    sb = list(S) + list(B)
    parts.append(_function_source('_SB', sb, (len(sb),), args, arg_names, m))
    dsb = [sp.diff(e, r) for r in desc.base for e in sb]
    parts.append(_function_source('_dSB', dsb, (len(dsb),), args, arg_names, m))
    names = ['singular_parts', 'A_parts', 'mass_matrix']
    if m >= 2:
        names.append('height_parts')
    if mm is not None:
        parts.append(_function_source('_MM', list(mm), (m * m,), args, arg_names, m))
        names.append('metric_parts')
    parts.append(_function_source('mass_matrix', list(mass), mass.shape, args, arg_names, m))
    if desc.wheels:
        w_xi, w_r = constraint_rows(desc, trig=False)
        parts.append(_function_source('omega_xi', list(w_xi), w_xi.shape, args, arg_names, m))
        parts.append(_function_source('omega_r', list(w_r), w_r.shape, args, arg_names, m))
        names += ['omega_xi', 'omega_r']
    helpers = _NUMERIC_HELPERS
    if mm is None:
        helpers = helpers.split('\n\ndef metric_parts')[0] + '\n'
    parts.append(helpers)
    parts.append(f'EVALUATORS = {tuple(names)!r}\n')
    return '\n\n'.join(parts), system_type
