"""
Fixtures of the gait_planner unit tests.

As in gait_mechanics' tests, the session uses its own model cache directory
(``GAIT_PLANNER_CACHE`` points to a session temporary directory), so the planning tests never
read or write the user's cache.
"""

from __future__ import annotations

from collections.abc import Iterator
import os
from pathlib import Path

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
