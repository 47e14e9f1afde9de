"""
Fixtures shared by the gait_mechanics unit tests.

Every test session uses its own model cache directory (``GAIT_PLANNER_CACHE`` points to a
session temporary directory seeded with a copy of the warm cache, gait_mechanics.testing), so
tests never write the user's cache; tests of a cold derivation use an empty directory of
their own.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
import functools
from pathlib import Path
from typing import Any

from gait_mechanics.testing import session_cache
import pytest


@pytest.fixture(scope='session', autouse=True)
def session_model_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """Give the session its own model cache, seeded from the warm one (gait_mechanics.testing)."""
    yield from session_cache(tmp_path_factory.mktemp('gait_planner_cache'))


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
