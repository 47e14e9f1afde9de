"""
On-disk cache of compiled models (generated Python source files; no sympy needed to load).

Cache keys are sha256 digests of the code version, the *content* of the derivation code
(description, lie, reduction and codegen modules) and of the system (the catalog module's
source for a catalog id, or the srepr fingerprint of a user description), never file times.
Parameters are arguments of the generated functions, so one entry serves every parameter
value.  The directory is ``$GAIT_PLANNER_CACHE``, else ``$XDG_CACHE_HOME/gait_planner``, else
``~/.cache/gait_planner``.  Writes are atomic (temporary file and rename).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
from pathlib import Path
import tempfile
import types

__all__ = [
    'CODE_VERSION',
    'catalog_key',
    'default_cache_dir',
    'description_key',
    'entry_path',
    'load_entry',
    'prune_entries',
    'source_digest',
    'store_entry',
]

#: Version of the derivation and code generation (bump when results or layout change).
CODE_VERSION = 'gait_planner-mechanics-1'

_PACKAGE_DIR = Path(__file__).resolve().parent
_DERIVATION_SOURCES = ('description.py', 'lie.py', 'codegen.py', 'cache.py',
                       'numeric_route.py')
_digest_memo: dict[str, str] = {}


def default_cache_dir() -> Path:
    """Return the cache directory from the environment (see the module docstring)."""
    env = os.environ.get('GAIT_PLANNER_CACHE')
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get('XDG_CACHE_HOME')
    if xdg:
        return Path(xdg).expanduser() / 'gait_planner'
    return Path.home() / '.cache' / 'gait_planner'


def source_digest() -> str:
    """Return a sha256 of the content of every module that shapes a derivation."""
    files = [_PACKAGE_DIR / name for name in _DERIVATION_SOURCES]
    files += sorted((_PACKAGE_DIR / 'reduction').glob('*.py'))
    h = hashlib.sha256(CODE_VERSION.encode())
    for path in files:
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def catalog_key(system_id: str, module_source: Path) -> str:
    """Return the cache key of a catalog system from its module's source content."""
    h = hashlib.sha256()
    for part in (CODE_VERSION, source_digest(), 'catalog', system_id):
        h.update(part.encode())
        h.update(b'\x00')
    h.update(module_source.read_bytes())
    return h.hexdigest()


def description_key(fingerprint: str, route: str = 'auto') -> str:
    """Return the cache key of a description from its srepr fingerprint and route."""
    h = hashlib.sha256()
    parts = (CODE_VERSION, source_digest(), 'description', fingerprint)
    if route != 'auto':  # the 'auto' key is the one of earlier versions
        parts += ('route', route)
    for part in parts:
        h.update(part.encode())
        h.update(b'\x00')
    return h.hexdigest()


def entry_path(cache_dir: Path, name: str, key: str) -> Path:
    """Return the file of the entry ``name`` with ``key`` in ``cache_dir``."""
    return Path(cache_dir) / f'{name}-{key[:24]}.py'


def load_entry(path: Path, key: str) -> types.ModuleType | None:
    """Import a cached module; return None if absent, unreadable or of another key."""
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location(f'_gait_planner_cache_{path.stem}', path)
    if spec is None or spec.loader is None:
        return None
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except (OSError, SyntaxError, ImportError, NameError, AttributeError, ValueError):
        return None
    if getattr(module, 'KEY', None) != key:
        return None
    return module


def store_entry(path: Path, source: str) -> None:
    """Write ``source`` to ``path`` atomically (creating the directory)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix='.tmp-', suffix='.py', dir=path.parent)
    try:
        with os.fdopen(fd, 'w', encoding='utf-8') as fh:
            fh.write(source)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def prune_entries(cache_dir: Path, name: str, keep: Path) -> int:
    """Remove the other entries of ``name`` (older code or system versions); return count."""
    removed = 0
    for path in Path(cache_dir).glob(f'{name}-*.py'):
        if path != keep and path.stem[len(name) + 1:].isalnum():
            try:
                path.unlink()
                removed += 1
            except OSError:
                pass
    return removed
