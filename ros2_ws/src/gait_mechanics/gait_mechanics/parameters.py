"""
Parameter resolution without sympy (shared by descriptions and compiled models).

Defaults, then a named parameter set, then explicit values; every value must be a finite
number and positive parameters (masses, lengths, inertias) must be > 0.
"""

from __future__ import annotations

from collections.abc import Mapping
import math

from gait_mechanics.errors import ModelError

__all__ = ['resolve_parameters']


def resolve_parameters(system_id: str, defaults: Mapping[str, float],
                       positive: Mapping[str, bool],
                       parameter_sets: Mapping[str, Mapping[str, float]],
                       params: Mapping[str, object] | None = None,
                       parameter_set: str | None = None) -> dict[str, float]:
    """
    Return the full parameter dict of a system.

    :param system_id: id used in messages.
    :param defaults: name -> default value, in the description's order.
    :param positive: name -> True if the value must be positive.
    :param parameter_sets: set name -> overrides.
    :param params: explicit overrides.
    :param parameter_set: name of a set to apply before ``params``.
    :raises ModelError: on an unknown set or parameter, a non-number, a non-finite value or
        a non-positive value of a positive parameter.
    """
    values = {name: float(v) for name, v in defaults.items()}
    layers: list[Mapping[str, object]] = []
    if parameter_set is not None:
        if parameter_set not in parameter_sets:
            known = ', '.join(parameter_sets) or '(none)'
            raise ModelError(f'parameter_set {parameter_set!r} is not defined for {system_id}; '
                             f'known: {known}.')
        layers.append(parameter_sets[parameter_set])
    if params:
        layers.append(params)
    for layer in layers:
        for name, raw in layer.items():
            if name not in values:
                known = ', '.join(values) or '(none)'
                raise ModelError(f'unknown parameter {name!r} for {system_id}; known: {known}.')
            if isinstance(raw, (bool, str, bytes)):
                raise ModelError(f'parameter {name} must be a number, got {raw!r}.')
            try:
                value = float(raw)  # int, float, numpy scalars
            except (TypeError, ValueError) as exc:
                raise ModelError(f'parameter {name} must be a number, got {raw!r}.') from exc
            if not math.isfinite(value):
                raise ModelError(f'parameter {name} must be finite, got {raw!r}.')
            if positive.get(name, False) and value <= 0:
                raise ModelError(f'parameter {name} must be positive, got {raw!r}.')
            values[name] = value
    return values
