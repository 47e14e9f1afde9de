"""
Explicit conversion of numbers and sympy objects to sympy expressions.

The mechanics core never hands a value to ``sympy.sympify`` (whose fallback parses strings):
:func:`as_expr` accepts exactly sympy objects and the exact Python number types, and rejects
everything else with a :class:`~gait_mechanics.errors.ModelError` naming the value.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import sympy as sp

from gait_mechanics.errors import ModelError

__all__ = ['as_expr']


def as_expr(value: Any, what: str) -> sp.Basic:
    """
    Return ``value`` as a sympy object, without any string-parsing path.

    sympy objects pass through unchanged; ``int`` becomes :class:`sympy.Integer`, ``float``
    :class:`sympy.Float` and :class:`fractions.Fraction` :class:`sympy.Rational`.

    :param value: a sympy object, int, float or Fraction.
    :param what: what the value is, for the error message (e.g. 'body b mass').
    :returns: the sympy object.
    :raises ModelError: for a string, a bool or any other type.
    """
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, str):
        raise ModelError(f'{what} must be a number or sympy expression, got the string '
                         f'{value!r}.')
    if isinstance(value, bool):
        raise ModelError(f'{what} must be a number or sympy expression, got the bool '
                         f'{value!r}.')
    if isinstance(value, int):
        return sp.Integer(value)
    if isinstance(value, float):
        return sp.Float(value)
    if isinstance(value, Fraction):
        return sp.Rational(value.numerator, value.denominator)
    raise ModelError(f'{what} must be a number or sympy expression, got {value!r} '
                     f'({type(value).__name__}).')
