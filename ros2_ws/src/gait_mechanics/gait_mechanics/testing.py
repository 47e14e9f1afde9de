"""
Test support shared by the suite's package tests (pytest fixtures' bodies; no pytest import).

:func:`session_cache` gives a test session its own model cache directory, seeded with a copy
of the compiled models of the configured cache (the one ``gaitplan cache --warm`` filled), so
tests never write the user's cache and yet every process a test starts finds the catalog
compiled (a cold cache would make such a process derive with sympy, slowly). Tests that need a
cold derivation point ``GAIT_PLANNER_CACHE`` at an empty directory of their own.
"""

from __future__ import annotations

from collections.abc import Iterator
import os
from pathlib import Path
import shutil

from gait_mechanics.cache import default_cache_dir

__all__ = ['session_cache']


def session_cache(path: Path) -> Iterator[Path]:
    """Point GAIT_PLANNER_CACHE at ``path`` (seeded from the current cache) until resumed."""
    source = default_cache_dir()
    if source.is_dir() and source.resolve() != path.resolve():
        for entry in source.iterdir():
            if entry.is_file():
                shutil.copy2(entry, path / entry.name)
    old = os.environ.get('GAIT_PLANNER_CACHE')
    os.environ['GAIT_PLANNER_CACHE'] = str(path)
    try:
        yield path
    finally:
        if old is None:
            os.environ.pop('GAIT_PLANNER_CACHE', None)
        else:
            os.environ['GAIT_PLANNER_CACHE'] = old
