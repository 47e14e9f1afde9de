"""
gait_mechanics installs and works without ROS: a fresh virtual environment, pip, gaitplan.

The package is copied out of the source tree (pip's setuptools build would leave build/ and
egg-info directories in ros2_ws/src) and installed with ``pip install <copy>[test]`` into a
venv without system site packages, from the package registry, with the suite's pins as
constraints so that the versions match requirements/. Every command then runs with an
environment that holds no ROS (no AMENT_PREFIX_PATH, PYTHONPATH or colcon overlay) and
``PATH`` starting with the venv: ``gaitplan systems``, ``gaitplan simulate vi_snakeboard
KD_phi1 --json``, ``gaitplan physics`` without the optional mujoco (a clear error) and pytest
over gait_mechanics' own tests (the two ament lint tests and the physics tests skip).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import re
import shutil
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / 'ros2_ws' / 'src' / 'gait_mechanics'
#: Variables a pip or a Python run may need here; everything else (ROS, colcon) is left out.
_KEEP = ('HOME', 'LANG', 'LC_ALL', 'TMPDIR', 'http_proxy', 'https_proxy', 'HTTP_PROXY',
         'HTTPS_PROXY', 'no_proxy', 'NO_PROXY', 'SSL_CERT_FILE', 'REQUESTS_CA_BUNDLE')


def _env(venv: Path, **extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k in _KEEP or k.startswith('PIP_')}
    env['PATH'] = os.pathsep.join([str(venv / 'bin'), '/usr/bin', '/bin'])
    env.update(extra)
    return env


def _run(argv: list[str], env: dict[str, str], cwd: Path, timeout: float) -> str:
    out = subprocess.run(argv, env=env, cwd=cwd, capture_output=True, text=True,
                         timeout=timeout, check=False)
    assert out.returncode == 0, f'{argv}: exit {out.returncode}\n{out.stdout[-3000:]}\n' \
        f'{out.stderr[-3000:]}'
    return out.stdout


@pytest.mark.slow
@pytest.mark.timeout(1800)
# In the realtime group: its pip install and compile load the machine, which the timing-
# sensitive process tests of that group must not share.
@pytest.mark.xdist_group('realtime')
def test_gait_mechanics_installs_with_pip_and_runs_without_ros(tmp_path: Path) -> None:
    venv = tmp_path / 'venv'
    subprocess.run([sys.executable, '-m', 'venv', str(venv)], check=True, timeout=300)
    copy = tmp_path / 'gait_mechanics'
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns(
        '__pycache__', 'build', '*.egg-info', '.pytest_cache'))
    env = _env(venv, GAIT_PLANNER_CACHE=str(tmp_path / 'cache'), MPLBACKEND='Agg')
    _run([str(venv / 'bin' / 'python'), '-m', 'pip', 'install', '--disable-pip-version-check',
          '-q', '-c', str(ROOT / 'requirements' / 'constraints.txt'), f'{copy}[test]'],
         env, tmp_path, 1200)

    # A plain environment: the venv's gaitplan, the installed package, no ROS anywhere.
    assert shutil.which('gaitplan', path=env['PATH']) == str(venv / 'bin' / 'gaitplan')
    probe = _run([str(venv / 'bin' / 'python'), '-c',
                  'import importlib.util, json, gait_mechanics\n'
                  'print(json.dumps([gait_mechanics.__file__,'
                  ' importlib.util.find_spec("rclpy") is not None,'
                  ' importlib.util.find_spec("ament_index_python") is not None]))'],
                 env, tmp_path, 120)
    module_file, has_rclpy, has_ament = json.loads(probe)
    assert Path(module_file).is_relative_to(venv)
    assert not has_rclpy and not has_ament

    systems = _run(['gaitplan', 'systems'], env, tmp_path, 300)
    assert 'vi_snakeboard' in systems and 'floating_snake' in systems
    answer = json.loads(_run(['gaitplan', 'simulate', 'vi_snakeboard', 'KD_phi1', '--json'],
                             env, tmp_path, 600))
    assert answer['system'] == 'vi_snakeboard' and answer['gait'] == 'KD_phi1'
    assert answer['fiber_coordinates'] == ['x', 'y', 'theta']
    assert abs(answer['net'][0]) > 0.1  # Ch. 8: KD phi1 drives the board along x
    # mujoco is an optional extra ([physics]), not installed here: a clear one-line error
    physics = subprocess.run(['gaitplan', 'physics', 'floating_snake', 'phi1'], env=env,
                             cwd=tmp_path, capture_output=True, text=True, timeout=300,
                             check=False)
    assert physics.returncode == 2, physics.stderr
    assert physics.stderr.strip().splitlines() == [
        "error: the physics twin needs the mujoco package: pip install "
        "'gait_mechanics[physics]' (or mujoco, pinned in requirements/python.txt)."]

    # The package's own tests, run from the repository (its pytest.ini and conftest.py),
    # against the installed package.
    report = _run([str(venv / 'bin' / 'python'), '-m', 'pytest', '-q', '-rs',
                   str(PACKAGE / 'test')], env, ROOT, 1500)
    summary = report.strip().splitlines()[-1]
    assert re.search(r'\d+ passed', summary) and not re.search(r'failed|error', summary), summary
    # the two ament lint tests and the physics tests (no mujoco), and only they
    assert '3 skipped' in summary, summary
    assert 'ament_flake8 is a ROS tool' in report and 'ament_pep257 is a ROS tool' in report
    assert "could not import 'mujoco'" in report
