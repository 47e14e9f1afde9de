"""
Reading a robot file safely: bytes to YAML data, whatever the file holds.

At most :data:`MAX_FILE_BYTES` are read; the file must be UTF-8 text without NUL bytes;
anchors and aliases (the "billion laughs" expansion), duplicate keys, tags other than YAML's
standard ones, nesting deeper than :data:`MAX_DEPTH` and more than :data:`MAX_NODES` values are
refused, each in one line naming the file and, where YAML gives it, the line. The schema is
:mod:`gait_common.robot_config`'s.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import yaml

from gait_common.text import brief, clip

__all__ = ['MAX_DEPTH', 'MAX_FILE_BYTES', 'MAX_NODES', 'RobotConfigError', 'parse_yaml',
           'path_label', 'read_text', 'read_yaml']

#: Largest robot file read, in bytes (the shipped files have 1-2 KiB).
MAX_FILE_BYTES = 256 * 1024
#: Deepest nesting of mappings and lists in a robot file (the schema needs 4).
MAX_DEPTH = 16
#: Most YAML nodes (scalars, lists, mappings) in a robot file (a shipped one has ~150):
#: PyYAML needs seconds for a few hundred thousand.
MAX_NODES = 10_000


class RobotConfigError(ValueError):
    """A robot configuration file is missing, unreadable or violates the schema."""


def path_label(path: Path | str) -> str:
    """Return a file path for a message (elided in the middle when very long)."""
    text = str(path)
    return text if len(text) <= 200 else f'{text[:100]}...{text[-97:]}'


def read_yaml(path: str | os.PathLike[str]) -> Any:
    """
    Read a YAML file of the suite safely and return its data.

    At most :data:`MAX_FILE_BYTES` are read; the file must be UTF-8 text without NUL bytes;
    anchors and aliases (``&a``, ``*a``: the "billion laughs" expansion), duplicate keys,
    tags other than YAML's standard ones, nesting deeper than :data:`MAX_DEPTH` and more
    than :data:`MAX_NODES` values are refused.

    :raises RobotConfigError: With a one-line message naming the file and, where YAML gives
        it, the line.
    """
    path = Path(path)
    return parse_yaml(read_text(path), path)


def read_text(path: Path) -> str:
    try:
        with path.open('rb') as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise RobotConfigError(
            f'{path_label(path)}: cannot read: {exc.strerror or exc}.') from None
    if len(raw) > MAX_FILE_BYTES:
        raise RobotConfigError(f'{path_label(path)}: larger than {MAX_FILE_BYTES} bytes; a '
                               'robot file has a few kilobytes.')
    try:
        text = raw.decode('utf-8')
    except UnicodeDecodeError as exc:
        raise RobotConfigError(f'{path_label(path)}: not UTF-8 text (byte {exc.start}); is it '
                               'a binary file?') from None
    if '\x00' in text:
        line = text.count('\n', 0, text.index('\x00')) + 1
        raise RobotConfigError(
            f'{path_label(path)}: line {line}: NUL byte; is it a binary file?')
    return text


class _YamlRefused(yaml.MarkedYAMLError):
    """A YAML construct robot files never need (anchor, alias, duplicate key, deep nesting)."""


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader without anchors, aliases or duplicate keys, with a nesting cap."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            raise _YamlRefused(problem='aliases (*name) are not allowed in a robot file',
                               problem_mark=event.start_mark)
        if getattr(event, 'anchor', None) is not None:
            raise _YamlRefused(problem='anchors (&name) are not allowed in a robot file',
                               problem_mark=event.start_mark)
        self._depth += 1
        self._nodes += 1
        if self._depth > MAX_DEPTH:
            raise _YamlRefused(problem=f'nested deeper than {MAX_DEPTH} levels',
                               problem_mark=event.start_mark)
        if self._nodes > MAX_NODES:
            raise _YamlRefused(problem=f'more than {MAX_NODES} values',
                               problem_mark=event.start_mark)
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        if isinstance(node, yaml.MappingNode):
            seen: set[Any] = set()
            for key_node, _ in node.value:
                if isinstance(key_node, yaml.ScalarNode):
                    key = (key_node.tag, key_node.value)
                    if key in seen:
                        raise _YamlRefused(problem=f'duplicate key {brief(key_node.value)}',
                                           problem_mark=key_node.start_mark)
                    seen.add(key)
        return super().construct_mapping(node, deep=deep)


def parse_yaml(text: str, path: Path) -> Any:
    try:
        loader = _StrictLoader(text)  # the reader already checks the characters
        try:
            return loader.get_single_data()
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or type(exc).__name__
        where = f'line {mark.line + 1}: ' if mark is not None else ''
        raise RobotConfigError(f'{path_label(path)}: {where}not valid YAML: '
                               f'{clip(problem, 120)}.') from None
    except yaml.reader.ReaderError as exc:
        line = text.count('\n', 0, max(0, exc.position)) + 1
        char = exc.character
        if not isinstance(char, int):
            char = ord(char[:1]) if char else 0
        raise RobotConfigError(f'{path_label(path)}: line {line}: not valid YAML: '
                               f'unacceptable character #x{char:04x}.') from None
    except (yaml.YAMLError, ValueError, OverflowError, TypeError, RecursionError,
            MemoryError) as exc:
        # e.g. an integer of more digits than Python converts, an impossible date
        reason = str(exc).split(':', 1)[0] or type(exc).__name__
        raise RobotConfigError(f'{path_label(path)}: not valid YAML: a value cannot be '
                               f'read: {clip(reason, 100)}.') from None
