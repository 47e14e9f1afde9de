"""ament_flake8 over the gait_mechanics package (the ROS 2 standard lint test)."""

from pathlib import Path

import pytest

# The package installs without ROS (pip into a plain venv); the lint tool comes with ROS.
main_with_errors = pytest.importorskip(
    'ament_flake8.main', reason='ament_flake8 is a ROS tool, absent without ROS').main_with_errors

PACKAGE_DIR = Path(__file__).resolve().parents[1]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8() -> None:
    rc, errors = main_with_errors(argv=[str(PACKAGE_DIR)])
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
