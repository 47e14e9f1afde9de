"""
The validation helpers of the robot-file schema (one set, for every section of the file).

A :class:`Section` is one mapping of the file with its key path (``''`` for the top level,
``joints[1]``, ``hardware.maestro``, ...) and its allowed keys; its readers check one field
each and raise :class:`~gait_common.robot_file.RobotConfigError` with a one-line message
``<key path>: <what was expected>, got <the value, elided>.`` (the loader puts the file in
front). The rules are the same in every section:

- a field that is absent takes its default, or is reported ``missing`` when it has none; a
  field given as ``null`` is a value like any other (so a number field refuses it);
- an optional sub-section (``planner``, ``hardware.maestro``, ...) that is absent or empty
  (``null``: a key with nothing under it) has its defaults; anything else but a mapping is
  refused;
- a number is an int or a float (never a bool), finite and at most the section's bound in
  magnitude; an integer field takes an int or an integral float;
- unknown keys are refused, naming up to three of them and the allowed ones.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Mapping, Sequence
import math
from typing import Any

from gait_common.robot_file import RobotConfigError
from gait_common.text import brief

__all__ = ['REQUIRED', 'Section', 'check_number', 'fail', 'key_label', 'number_text']

#: Default of a field that must be given (absent: ``missing``).
REQUIRED: Any = object()


def fail(key: str, message: str) -> RobotConfigError:
    """Return the error ``<key>: <message>.``."""
    return RobotConfigError(f'{key}: {message}.')


def key_label(key: Any) -> str:
    """Return a mapping key for a key path: plain when a short identifier, else a brief repr."""
    plain = isinstance(key, str) and key.isidentifier() and len(key) <= 40
    return key if plain else brief(key, 40)


def number_text(bound: float) -> str:
    """Return a bound as messages show it (an int in full, a float in ``%g``)."""
    return str(bound) if isinstance(bound, int) else f'{bound:g}'


class Section:
    """One mapping of a robot file, read field by field (see the module docstring)."""

    def __init__(self, value: Any, path: str, allowed: Collection[str] | None, *, bound: float,
                 label: str = '') -> None:
        """
        Check that ``value`` is a mapping with only ``allowed`` keys (None: any keys).

        :param path: The key path of the mapping ('' at the top level of the file).
        :param bound: The largest magnitude of a number in it (and in its sub-sections).
        :param label: How its own errors name it (default: ``path``).
        """
        self.path = path
        self.label = label or path
        self.bound = bound
        if not isinstance(value, Mapping):
            raise fail(self.label, f'must be a mapping, got {type(value).__name__} '
                       f'{brief(value)}')
        self.data: Mapping[Any, Any] = value
        extra = [] if allowed is None else sorted(key_label(k) for k in value
                                                  if k not in allowed)
        if extra:
            more = f' and {len(extra) - 3} more' if len(extra) > 3 else ''
            raise fail(self.label, f'unknown key(s) {", ".join(extra[:3])}{more}; allowed: '
                       f'{", ".join(sorted(allowed))}')

    def key(self, name: str) -> str:
        """Return the key path of a field."""
        return f'{self.path}.{name}' if self.path else name

    def __contains__(self, name: str) -> bool:
        """Return True when the field is given (``null`` included)."""
        return name in self.data

    def raw(self, name: str, default: Any = REQUIRED) -> Any:
        """Return a field's value as given, its default when absent."""
        if name in self.data:
            return self.data[name]
        if default is REQUIRED:
            raise fail(self.key(name), 'missing')
        return default

    def section(self, name: str, allowed: Collection[str] | None) -> Section:
        """Return an optional sub-mapping; absent or ``null`` is empty (its defaults)."""
        value = self.data.get(name)
        return Section({} if value is None else value, self.key(name), allowed,
                       bound=self.bound)

    def items(self, name: str, *, what: str = '') -> Iterator[tuple[str, Any]]:
        """
        Yield ``(key path, item)`` of a field that must be a non-empty list.

        :param what: The message when it is absent or empty (default: must be a non-empty
            list).
        """
        value = self.data.get(name)
        if what and (value is None or (isinstance(value, Sequence) and not value)):
            raise fail(self.key(name), what)
        value = self.raw(name)
        if not isinstance(value, Sequence) or isinstance(value, str) or not value:
            raise fail(self.key(name), f'must be a non-empty list, got {brief(value)}')
        for i, item in enumerate(value):
            yield f'{self.key(name)}[{i}]', item

    def string(self, name: str, default: Any = REQUIRED, *, allow_empty: bool = False) -> str:
        """Return a string field (non-empty unless ``allow_empty``)."""
        value = self.raw(name, default)
        if not isinstance(value, str) or (not allow_empty and not value.strip()):
            raise fail(self.key(name), f'must be a non-empty string, got {brief(value)}')
        return value

    def boolean(self, name: str, default: Any = REQUIRED) -> bool:
        """Return a true/false field."""
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise fail(self.key(name), f'must be true or false, got {brief(value)}')
        return value

    def number(self, name: str, default: Any = REQUIRED, *, positive: bool = False) -> float:
        """Return a finite number field, at most the section's bound in magnitude."""
        return check_number(self.raw(name, default), self.key(name), bound=self.bound,
                            positive=positive)

    def integer(self, name: str, default: Any = REQUIRED, *, positive: bool = False) -> int:
        """Return an integer field (an int or an integral float), within the bound."""
        key = self.key(name)
        value = check_number(self.raw(name, default), key, bound=self.bound, positive=positive)
        if value != int(value):
            raise fail(key, f'must be an integer, got {brief(self.raw(name, default))}')
        return int(value)

    def direction(self, name: str = 'direction') -> int:
        """Return a direction field: 1 or -1 (default 1)."""
        value = self.raw(name, 1)
        if isinstance(value, bool) or not isinstance(value, int | float) or \
                value not in (1, -1):
            raise fail(self.key(name), f'must be 1 or -1, got {brief(value)}')
        return int(value)


def check_number(value: Any, key: str, *, bound: float, positive: bool = False) -> float:
    """
    Return ``value`` as a float: a number (not a bool), finite, ``|value| <= bound``.

    :raises RobotConfigError: Naming ``key`` and what was expected.
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise fail(key, f'must be a number, got {brief(value)}')
    if isinstance(value, float) and not math.isfinite(value):
        raise fail(key, f'must be finite, got {brief(value)}')
    if abs(value) > bound:  # exact for ints of any size
        raise fail(key, f'must be at most {number_text(bound)} in magnitude, got '
                   f'{brief(value)}')
    if positive and not value > 0:
        raise fail(key, f'must be > 0, got {brief(value)}')
    return float(value)
