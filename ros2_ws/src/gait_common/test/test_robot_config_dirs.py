"""
Where gait_common.robot_config finds robot files, and what importing gait_common costs.

Robot ids resolve in ``$GAIT_ROBOT_CONFIG_PATH`` first, then in gait_bringup's share
directory found through the ament index (``get_package_share_directory``), never by looking
around the source tree; an explicit file path needs neither.
"""

from __future__ import annotations

import json
from pathlib import Path
import shutil
import subprocess
import sys

from ament_index_python.packages import get_package_share_directory
from gait_common.robot_config import config_dirs, list_robots, load_robot, RobotConfigError
import pytest

SRC = Path(__file__).resolve().parents[2]
SHIPPED = SRC / 'gait_bringup' / 'config' / 'robots'


def _prefix_with_bringup(root: Path, robots: dict[str, str]) -> Path:
    """Make an install prefix whose ament index has gait_bringup with ``robots`` files."""
    (root / 'share' / 'ament_index' / 'resource_index' / 'packages').mkdir(parents=True)
    (root / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'gait_bringup').touch()
    robots_dir = root / 'share' / 'gait_bringup' / 'config' / 'robots'
    robots_dir.mkdir(parents=True)
    for name, source in robots.items():
        text = (SHIPPED / f'{source}.yaml').read_text().replace(
            f'robot: {source}', f'robot: {name}')
        (robots_dir / f'{name}.yaml').write_text(text)
    return root


def test_robot_files_come_from_the_ament_index_share_directory(monkeypatch):
    monkeypatch.delenv('GAIT_ROBOT_CONFIG_PATH', raising=False)
    share = Path(get_package_share_directory('gait_bringup'))
    assert config_dirs() == [share / 'config' / 'robots']
    assert load_robot('sim_trikke').path.parent == share / 'config' / 'robots'


def test_only_the_indexed_gait_bringup_is_searched(monkeypatch, tmp_path):
    prefix = _prefix_with_bringup(tmp_path / 'prefix', {'only_robot': 'sim_trikke'})
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(prefix))
    monkeypatch.delenv('GAIT_ROBOT_CONFIG_PATH', raising=False)
    assert list_robots() == ['only_robot']  # not the source tree's files
    assert load_robot('only_robot').system == 'trikke'
    with pytest.raises(RobotConfigError, match=r"unknown robot 'sim_trikke'; known robots: "
                                               r'only_robot\.'):
        load_robot('sim_trikke')


def test_the_environment_path_comes_first(monkeypatch, tmp_path):
    extra = tmp_path / 'extra'
    extra.mkdir()
    text = (SHIPPED / 'sim_trikke.yaml').read_text()
    (extra / 'sim_trikke.yaml').write_text(text.replace('description:', 'description: mine.', 1))
    monkeypatch.setenv('GAIT_ROBOT_CONFIG_PATH', str(extra))
    assert config_dirs()[0] == extra
    assert load_robot('sim_trikke').path == extra / 'sim_trikke.yaml'
    assert 'sim_vi_snakeboard' in list_robots()  # the share directory is still searched


def test_without_gait_bringup_an_explicit_path_still_loads(monkeypatch, tmp_path):
    (tmp_path / 'empty').mkdir()
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path / 'empty'))
    monkeypatch.delenv('GAIT_ROBOT_CONFIG_PATH', raising=False)
    assert config_dirs() == [] and list_robots() == []
    copy = tmp_path / 'sim_trikke.yaml'
    shutil.copy(SHIPPED / 'sim_trikke.yaml', copy)
    assert load_robot(str(copy)).robot == 'sim_trikke'
    with pytest.raises(RobotConfigError, match='unknown robot'):
        load_robot('sim_trikke')
    monkeypatch.delenv('AMENT_PREFIX_PATH')
    assert config_dirs() == []  # no ament index at all: no crash either


@pytest.mark.parametrize('module', ['gait_common', 'gait_common.robot_config',
                                    'gait_common.ros'])
def test_importing_gait_common_imports_no_sympy(module):
    code = (f'import json, sys, {module}\n'
            'print(json.dumps(sorted({m.split(".")[0] for m in sys.modules})))\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=120, check=False)
    assert out.returncode == 0, out.stderr[-2000:]
    loaded = set(json.loads(out.stdout.splitlines()[-1]))
    assert module.split('.')[0] in loaded
    assert not loaded & {'sympy', 'scipy', 'matplotlib'}, sorted(loaded)
