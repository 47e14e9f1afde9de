"""ament_pep257 over the gait_mechanics package (the ROS 2 standard docstring lint test)."""

from pathlib import Path

import pytest

# The package installs without ROS (pip into a plain venv); the lint tool comes with ROS.
main = pytest.importorskip(
    'ament_pep257.main', reason='ament_pep257 is a ROS tool, absent without ROS').main

PACKAGE_DIR = Path(__file__).resolve().parents[1]


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257() -> None:
    rc = main(argv=[str(PACKAGE_DIR)])
    assert rc == 0, 'Found code style errors / warnings'
