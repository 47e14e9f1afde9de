"""
Fixtures shared by the gait_mechanics unit tests.

Every test session uses its own model cache directory (``GAIT_PLANNER_CACHE`` points to a
session temporary directory), so tests never read or write the user's cache and a cold
derivation is exercised once per session.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
import functools
import os
from pathlib import Path
from typing import Any

import pytest


@pytest.fixture(scope='session', autouse=True)
def session_model_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """Point GAIT_PLANNER_CACHE at a fresh directory for the whole session."""
    path = tmp_path_factory.mktemp('gait_planner_cache')
    old = os.environ.get('GAIT_PLANNER_CACHE')
    os.environ['GAIT_PLANNER_CACHE'] = str(path)
    yield path
    if old is None:
        os.environ.pop('GAIT_PLANNER_CACHE', None)
    else:
        os.environ['GAIT_PLANNER_CACHE'] = old


@functools.cache
def _derive(system_id: str) -> Any:
    from gait_mechanics.model import derive

    return derive(system_id)


@pytest.fixture(scope='session')
def derived() -> Callable[[str], Any]:
    """Return a function giving the symbolic ReducedModel of a system, once per session."""
    return _derive


@pytest.fixture(scope='session')
def model_of(session_model_cache: Path) -> Callable[..., Any]:
    """Return a function loading a compiled model (load_model) in the session cache."""
    from gait_mechanics.model import load_model

    def get(system_id: str, params: dict[str, float] | None = None,
            parameter_set: str | None = None) -> Any:
        return load_model(system_id, params, parameter_set)

    return get
