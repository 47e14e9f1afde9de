"""
Reading a user's YAML file (system or gait description) safely, with the line of every value.

At most :data:`MAX_FILE_BYTES` are read; the file must be UTF-8 text without NUL bytes;
anchors and aliases (the "billion laughs" expansion), duplicate keys, tags other than YAML's
standard ones, nesting deeper than :data:`MAX_DEPTH` and more than :data:`MAX_NODES` values
are refused, each in one line naming the file and the line.  Nothing in the file is executed:
only PyYAML's safe scalar constructors run.

:func:`read_located` returns the data together with a :class:`Located` index that gives the
1-based line of any value by its key path, so that schema errors can name the line.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import os
from pathlib import Path
from typing import Any

import yaml

from gait_mechanics.errors import ModelError

__all__ = ['MAX_DEPTH', 'MAX_FILE_BYTES', 'MAX_NODES', 'Located', 'YamlFileError',
           'parse_located', 'read_located']

#: Largest description file read, in bytes (the eight thesis systems have 1-3 KiB).
MAX_FILE_BYTES = 256 * 1024
#: Deepest nesting of mappings and lists (a description needs 4).
MAX_DEPTH = 16
#: Most YAML nodes (scalars, lists, mappings) in one file.
MAX_NODES = 20_000

_STANDARD_TAGS = frozenset(f'tag:yaml.org,2002:{t}' for t in
                           ('str', 'int', 'float', 'bool', 'null', 'map', 'seq'))


class YamlFileError(ModelError):
    """A description file is unreadable, not YAML, or uses a construct that is refused."""


def _label(path: Path | str) -> str:
    text = str(path)
    return text if len(text) <= 200 else f'{text[:100]}...{text[-97:]}'


@dataclass
class Located:
    """The line (1-based) of each value of a parsed file, by key path (tuple of keys/indices)."""

    path: Path
    lines: dict[tuple[Any, ...], int] = field(default_factory=dict)

    def line(self, keys: tuple[Any, ...]) -> int | None:
        """Return the line of ``keys`` or of its nearest enclosing value that has one."""
        keys = tuple(keys)
        while True:
            if keys in self.lines:
                return self.lines[keys]
            if not keys:
                return None
            keys = keys[:-1]

    def where(self, keys: tuple[Any, ...]) -> str:
        """Return ``'FILE: line N: key a.b[0]'`` for a message."""
        line = self.line(keys)
        key = ''.join(f'[{k}]' if isinstance(k, int) else (f'.{k}' if i else str(k))
                      for i, k in enumerate(keys))
        parts = [_label(self.path)]
        if line is not None:
            parts.append(f'line {line}')
        if key:
            parts.append(f'key {key}')
        return ': '.join(parts)


class _Refused(yaml.MarkedYAMLError):
    """A YAML construct a description never needs."""


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader without anchors, aliases or duplicate keys, with nesting and size caps."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            raise _Refused(problem='aliases (*name) are not allowed',
                           problem_mark=event.start_mark)
        if getattr(event, 'anchor', None) is not None:
            raise _Refused(problem='anchors (&name) are not allowed',
                           problem_mark=event.start_mark)
        self._depth += 1
        self._nodes += 1
        if self._depth > MAX_DEPTH:
            raise _Refused(problem=f'nested deeper than {MAX_DEPTH} levels',
                           problem_mark=event.start_mark)
        if self._nodes > MAX_NODES:
            raise _Refused(problem=f'more than {MAX_NODES} values',
                           problem_mark=event.start_mark)
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
        if node.tag not in _STANDARD_TAGS:
            raise _Refused(problem=f'tag {node.tag[:60]!r} is not allowed',
                           problem_mark=node.start_mark)
        return node


def _convert(loader: _StrictLoader, node: yaml.Node, keys: tuple[Any, ...],
             lines: dict[tuple[Any, ...], int]) -> Any:
    lines[keys] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out: dict[Any, Any] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise _Refused(problem='a mapping key must be a plain value',
                               problem_mark=key_node.start_mark)
            key = loader.construct_object(key_node)
            if isinstance(key, (int, float, bool)) or key is None:
                key = str(key_node.value)
            if key in out:
                raise _Refused(problem=f'duplicate key {str(key)[:60]!r}',
                               problem_mark=key_node.start_mark)
            out[key] = _convert(loader, value_node, (*keys, key), lines)
            lines[(*keys, key)] = key_node.start_mark.line + 1
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_convert(loader, item, (*keys, i), lines) for i, item in enumerate(node.value)]
    return loader.construct_object(node)


def parse_located(text: str, path: Path | str) -> tuple[Any, Located]:
    """
    Parse YAML ``text`` (of the file ``path``, for messages) into data and line index.

    :raises YamlFileError: one line naming the file and the line.
    """
    path = Path(path)
    located = Located(path)
    try:
        loader = _StrictLoader(text)
        try:
            node = loader.get_single_node()
            data = None if node is None else _convert(loader, node, (), located.lines)
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = str(exc.problem or exc.context or type(exc).__name__)
        where = f'line {mark.line + 1}: ' if mark is not None else ''
        raise YamlFileError(f'{_label(path)}: {where}not valid YAML: {problem[:120]}.') \
            from None
    except yaml.reader.ReaderError as exc:
        line = text.count('\n', 0, max(0, exc.position)) + 1
        raise YamlFileError(f'{_label(path)}: line {line}: not valid YAML: unacceptable '
                            'character.') from None
    except (yaml.YAMLError, ValueError, OverflowError, TypeError, RecursionError,
            MemoryError) as exc:
        reason = str(exc).split(':', 1)[0][:120] or type(exc).__name__
        raise YamlFileError(f'{_label(path)}: not valid YAML: {reason}.') from None
    return data, located


def read_located(path: str | os.PathLike[str]) -> tuple[Any, Located]:
    """
    Read a YAML file safely (see the module docstring) and return (data, line index).

    :raises YamlFileError: unreadable, too large, not UTF-8, NUL bytes, or refused YAML.
    """
    path = Path(path)
    try:
        with path.open('rb') as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise YamlFileError(f'{_label(path)}: cannot read: {exc.strerror or exc}.') from None
    if len(raw) > MAX_FILE_BYTES:
        raise YamlFileError(f'{_label(path)}: larger than {MAX_FILE_BYTES} bytes; a '
                            'description file has a few kilobytes.')
    try:
        text = raw.decode('utf-8')
    except UnicodeDecodeError as exc:
        raise YamlFileError(f'{_label(path)}: not UTF-8 text (byte {exc.start}); is it a '
                            'binary file?') from None
    if '\x00' in text:
        line = text.count('\n', 0, text.index('\x00')) + 1
        raise YamlFileError(f'{_label(path)}: line {line}: NUL byte; is it a binary file?')
    return parse_located(text, path)
