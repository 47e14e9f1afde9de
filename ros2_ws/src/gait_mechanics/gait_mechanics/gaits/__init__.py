"""
Gaits: closed base-space curves, their representations and the dissertation's library.

Public API (the planner uses these names):

- :func:`library_gaits` ``(system_id) -> tuple[GaitSpec, ...]``
- :func:`get_gait` ``(system_id, name) -> Gait``
- :func:`expression_gait` ``(system_id, expressions, ...) -> ExpressionGait``
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import math

from gait_mechanics.errors import GaitError
from gait_mechanics.gaits.base import CLOSURE_TOL, ExpressionGait, FourierGait, Gait
from gait_mechanics.gaits.library import Claim, claim_verdict, GaitSpec, library
from gait_mechanics.gaits.piecewise import PiecewiseGait, PolygonGait, smooth_step

__all__ = [
    'CLOSURE_TOL',
    'Claim',
    'ExpressionGait',
    'FourierGait',
    'Gait',
    'GaitSpec',
    'PiecewiseGait',
    'PolygonGait',
    'claim_verdict',
    'expression_gait',
    'get_gait',
    'get_spec',
    'library_gaits',
    'smooth_step',
]


def library_gaits(system_id: str) -> tuple[GaitSpec, ...]:
    """
    Return the library gaits of a system (its thesis gaits and reconstructions).

    :param system_id: a catalog id.
    :returns: the gait specs, in the thesis' order.
    :raises GaitError: for an unknown system id (the message lists the known ones).
    """
    return library(system_id)


def get_spec(system_id: str, name: str) -> GaitSpec:
    """
    Return the library entry ``name`` of ``system_id``.

    :raises GaitError: for an unknown gait (the message lists the system's gaits).
    """
    specs = library(system_id)
    for spec in specs:
        if spec.name == name:
            return spec
    known = ', '.join(s.name for s in specs)
    raise GaitError(f'unknown gait {name!r} for {system_id}; known: {known}.')


def get_gait(system_id: str, name: str) -> Gait:
    """
    Return the library gait ``name`` of ``system_id``.

    :raises GaitError: for an unknown gait (the message lists the system's gaits).
    """
    return get_spec(system_id, name).gait


def expression_gait(system_id: str, expressions: Sequence[str], *, name: str = 'custom',
                    params: Mapping[str, float] | None = None,
                    parameter_set: str | None = None, scale: float = 1.0,
                    offset: Sequence[float] = (), phase: float = 0.0,
                    period: float = 2.0 * math.pi, description: str = '') -> ExpressionGait:
    """
    Build a user gait for ``system_id`` from one expression in t per base variable.

    The expressions may use the system's parameter names (with their values after
    ``params``/``parameter_set``), ``t``, ``pi``, ``e`` and the whitelisted functions of
    :mod:`gait_mechanics.expr`.

    :param system_id: a system id or a description file
        (:func:`gait_mechanics.registry.resolve_system`).
    :param expressions: one expression per base variable, in base-variable order.
    :param name: the gait's name.
    :param params: parameter overrides.
    :param parameter_set: a named parameter set of the system.
    :param scale: amplitude scale about the cycle mean.
    :param offset: added to every base variable.
    :param phase: cycle-phase shift (radians).
    :param period: seconds per cycle.
    :param description: one line.
    :returns: the gait (checked closed).
    :raises GaitError: wrong number of expressions, a parse error (with a caret), a non-finite
        value, or a curve that does not close (with the gap).
    """
    from gait_mechanics.errors import ModelError
    from gait_mechanics.registry import load_system_description

    try:
        desc = load_system_description(system_id)
        values = desc.resolve_parameters(params, parameter_set)
    except ModelError as exc:
        raise GaitError(str(exc)) from None
    exprs = tuple(expressions)
    if len(exprs) != len(desc.base):
        raise GaitError(f'{system_id} has {len(desc.base)} base variables '
                        f'({", ".join(desc.base_names)}); got {len(exprs)} expression(s).')
    gait = ExpressionGait(name=name, description=description, expressions=exprs,
                          values=tuple(sorted(values.items())), scale=float(scale),
                          offset=tuple(float(v) for v in offset), phase=float(phase),
                          period=float(period))
    gait.check_closed()
    return gait
