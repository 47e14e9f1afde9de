"""
Fixtures of the gait_planner unit tests.

As in gait_mechanics' tests, the session uses its own model cache directory
(``GAIT_PLANNER_CACHE`` points to a session temporary directory seeded with a copy of the warm
cache), so the planning tests never write the user's cache.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from gait_mechanics.testing import session_cache
import pytest


@pytest.fixture(scope='session', autouse=True)
def session_model_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """Give the session its own model cache, seeded from the warm one (gait_mechanics.testing)."""
    yield from session_cache(tmp_path_factory.mktemp('gait_planner_cache'))
