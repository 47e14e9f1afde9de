"""
Where systems are found: the built-in catalog, then description files on GAIT_SYSTEM_PATH.

``GAIT_SYSTEM_PATH`` is a list of directories (separated by ``os.pathsep``); every ``*.yaml``
file in them (not recursive) is a system description file
(:mod:`gait_mechanics.description_file`).  Anywhere a system id is accepted, an explicit
file path (containing a path separator or ending in ``.yaml``/``.yml``) works too.  A file that
reuses a built-in id is refused, never shadows it; two files with one id on the path are
refused too (the message names both).

This module imports neither numpy nor sympy until a description is actually read.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
import os
from pathlib import Path
import re
from typing import Any

from gait_mechanics.catalog import SYSTEM_IDS
from gait_mechanics.errors import ModelError

__all__ = ['ENV_VAR', 'SystemSource', 'is_file_reference', 'list_systems', 'load_system',
           'load_system_description', 'resolve_system', 'search_path', 'system_facts']

#: Environment variable listing directories of description files.
ENV_VAR = 'GAIT_SYSTEM_PATH'
_SUFFIXES = ('.yaml', '.yml')
#: Most description files read from one directory.
_MAX_FILES = 500


@dataclass(frozen=True)
class SystemSource:
    """Where a system comes from: ``origin`` is 'built-in' or the file's path."""

    id: str
    origin: str
    path: Path | None = None

    @property
    def builtin(self) -> bool:
        """Return True for a catalog system."""
        return self.path is None


def search_path() -> list[Path]:
    """Return the directories of GAIT_SYSTEM_PATH, in order (empty entries skipped)."""
    raw = os.environ.get(ENV_VAR, '')
    return [Path(p).expanduser() for p in raw.split(os.pathsep) if p.strip()]


def is_file_reference(text: str) -> bool:
    """Return True if ``text`` names a file rather than an id."""
    return (os.sep in text or (os.altsep is not None and os.altsep in text)
            or text.endswith(_SUFFIXES))


def _peek_id(path: Path) -> str:
    """Return the id of a description file (reads it safely; no derivation)."""
    from gait_mechanics.safe_yaml import read_located

    data, located = read_located(path)
    if not isinstance(data, dict) or not isinstance(data.get('id'), str):
        raise ModelError(f'{located.where(("id",))}: expected a description file with an '
                         'id.')
    return data['id']


def _path_files() -> list[Path]:
    files: list[Path] = []
    for directory in search_path():
        if not directory.is_dir():
            continue
        found = sorted(p for p in directory.iterdir() if p.suffix in _SUFFIXES and p.is_file())
        files.extend(found[:_MAX_FILES])
    return files


def _check_not_builtin(sid: str, path: Path) -> None:
    if sid in SYSTEM_IDS:
        raise ModelError(f'{path}: id {sid!r} is a built-in system; a description file may '
                         'not reuse it (give the file an id of its own).')


def list_systems(*, errors: list[str] | None = None) -> list[SystemSource]:
    """
    Return every system: the built-ins, then the files on GAIT_SYSTEM_PATH.

    :param errors: if given, broken or refused files are reported here (one line each)
        instead of raising.
    :raises ModelError: for a broken or refused file when ``errors`` is None.
    """
    out = [SystemSource(sid, 'built-in') for sid in SYSTEM_IDS]
    seen: dict[str, Path] = {}
    for path in _path_files():
        try:
            sid = _peek_id(path)
            _check_not_builtin(sid, path)
            if sid in seen:
                raise ModelError(f'{path}: id {sid!r} is also defined by {seen[sid]}; ids on '
                                 f'{ENV_VAR} must be unique.')
        except ModelError as exc:
            if errors is None:
                raise
            errors.append(str(exc).splitlines()[0])
            continue
        seen[sid] = path
        out.append(SystemSource(sid, str(path), path))
    return out


def resolve_system(system: str) -> SystemSource:
    """
    Return where ``system`` (an id or a file path) comes from.

    :raises ModelError: for an unknown id (listing the known ones), a missing file or a file
        that reuses a built-in id.
    """
    if not isinstance(system, str) or not system:
        raise ModelError(f'a system must be an id or a file path, got {system!r}.')
    if is_file_reference(system):
        path = Path(system).expanduser()
        if not path.is_file():
            raise ModelError(f'{system}: no such description file.')
        sid = _peek_id(path)
        _check_not_builtin(sid, path)
        return SystemSource(sid, str(path), path)
    if system in SYSTEM_IDS:
        return SystemSource(system, 'built-in')
    errors: list[str] = []
    systems = list_systems(errors=errors)
    twice = [e for e in errors if f'id {system!r} is also defined by' in e]
    if twice:  # two files with this id on the path: refused, never the first one taken
        raise ModelError(twice[0])
    matches = [s for s in systems if s.id == system]
    if matches:
        return matches[0]
    known = [s.id for s in systems]
    raise ModelError(f'unknown system {system!r}; known systems: {", ".join(known)} (files '
                     f'are looked for on {ENV_VAR}).')


def load_system_description(system: str) -> Any:
    """Return the :class:`SystemDescription` of an id or a file path."""
    source = resolve_system(system)
    if source.builtin:
        from gait_mechanics.catalog import get_description

        return get_description(source.id)
    from gait_mechanics.description_file import load_description_file

    assert source.path is not None
    return load_description_file(source.path)


def load_system(system: str, params: Mapping[str, float] | None = None,
                parameter_set: str | None = None, *, route: str = 'auto') -> Any:
    """
    Return the compiled model of a built-in id, an id on GAIT_SYSTEM_PATH or a file path.

    Files are compiled into the content-keyed cache (:func:`model.compile_description`).
    """
    from gait_mechanics import model

    source = resolve_system(system)
    if source.builtin:
        return model.load_model(source.id, params, parameter_set)
    return model.compile_description(load_system_description(system), params, parameter_set,
                                     route=route)


def _plain_number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    number = float(value)
    return number if number == number and abs(number) != float('inf') else None


def _plain_facts(data: Any) -> Any:
    """
    Return the facts of parsed description data whose base, parameters and sets are plain.

    Plain: names that are identifiers, parameter defaults and set values that are numbers
    (not expressions).  Anything else gives None, and the caller reads the file with the full
    reader (:mod:`gait_mechanics.description_file`), whose messages name file, line and key.
    """
    from gait_mechanics.model import ParameterFacts, SystemFacts

    def name_ok(v: Any) -> bool:
        return isinstance(v, str) and v.isidentifier() and v.isascii() and \
            v not in ('t', 'pi', 'e')

    if not isinstance(data, dict) or not isinstance(data.get('id'), str) or \
            not re.fullmatch(r'[a-z][a-z0-9_]{0,63}', data['id']):
        return None
    base, raw_params = data.get('base'), data.get('parameters')
    raw_sets = data.get('parameter_sets') or {}
    if not isinstance(base, list) or not base or not all(name_ok(b) for b in base) or \
            not isinstance(raw_params, list) or not isinstance(raw_sets, dict):
        return None
    params = []
    keys = {'name', 'default', 'unit', 'meaning', 'positive'}
    for item in raw_params:
        if not isinstance(item, dict) or not set(item) <= keys:
            return None
        default = _plain_number(item.get('default'))
        unit, positive = item.get('unit', ''), item.get('positive', True)
        if not name_ok(item.get('name')) or default is None or not isinstance(unit, str) or \
                not isinstance(positive, bool) or (positive and default <= 0):
            return None
        params.append(ParameterFacts(item['name'], default, unit, positive))
    names = [*base, *(p.name for p in params)]
    if len(set(names)) != len(names):
        return None
    sets: dict[str, dict[str, float]] = {}
    for set_name, overrides in raw_sets.items():
        if not name_ok(set_name) or not isinstance(overrides, dict):
            return None
        values = {k: _plain_number(v) for k, v in overrides.items()}
        if not set(values) <= {p.name for p in params} or None in values.values():
            return None
        sets[set_name] = values
    return SystemFacts(id=data['id'], base_names=tuple(base), parameters=tuple(params),
                       parameter_sets=sets)


def system_facts(system: str) -> Any:
    """
    Return the :class:`~gait_mechanics.model.SystemFacts` of an id or a description file.

    What a robot file is checked against (base variables, parameters, parameter sets), without
    sympy where possible: a built-in from its compiled model's metadata
    (:func:`gait_mechanics.model.system_facts`, a warm cache), a description file from its
    YAML when those entries are plain names and numbers (else by the full reader, which imports
    sympy).  The rest of a file (bodies, wheels, ...) is checked when its model is loaded.

    :raises ModelError: unknown system, missing or broken file, a file reusing a built-in id.
    """
    source = resolve_system(system)
    if source.builtin:
        from gait_mechanics.model import system_facts as builtin_facts

        return builtin_facts(source.id)
    from gait_mechanics.safe_yaml import read_located

    assert source.path is not None
    data, _ = read_located(source.path)
    facts = _plain_facts(data)
    if facts is None:
        from gait_mechanics.description_file import load_description_file
        from gait_mechanics.model import ParameterFacts, SystemFacts

        desc = load_description_file(source.path, check=False)
        facts = SystemFacts(
            id=desc.id, base_names=tuple(desc.base_names),
            parameters=tuple(ParameterFacts(p.name, float(p.default), p.unit, p.positive)
                             for p in desc.parameters),
            parameter_sets={k: dict(v) for k, v in desc.parameter_sets.items()})
    return facts
