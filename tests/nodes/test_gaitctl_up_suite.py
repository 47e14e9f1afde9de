"""
``gaitctl up`` over DDS with real processes: a robot file given by path reaches every node, and
a second suite on the same ROS domain is refused while the first keeps running.
"""

import json
from pathlib import Path
import shutil
import subprocess
import sys

import pytest
import yaml

pytestmark = [pytest.mark.ros, pytest.mark.xdist_group('realtime')]

ROBOTS = Path(__file__).resolve().parents[2] / 'ros2_ws' / 'src' / 'gait_bringup' / 'config' / \
    'robots'
SUITE_NAMES = ('/gait_planner', '/gait_executor', '/mock_bridge')


def _exe():
    exe = shutil.which('gaitctl')
    assert exe, 'gaitctl is not on PATH (run the tests with scripts/env)'
    return exe


def _gaitctl(*args, timeout=120):
    exe = shutil.which('gaitctl')
    argv = [exe, *args] if exe else [sys.executable, '-m', 'gait_bringup.gaitctl', *args]
    return subprocess.run(argv, capture_output=True, text=True, timeout=timeout)


def test_up_with_a_file_path_runs_every_node_on_that_file(spawn, ros_domain_id, wait_until,
                                                          tmp_path):
    # A copy outside every robot directory, under a path the parameter parser must not
    # misread (a space, a colon, a non-ASCII letter), with a joint name of its own.
    data = yaml.safe_load((ROBOTS / 'sim_trikke.yaml').read_text())
    data['robot'] = 'lab_copy'
    data['joints'][0]['name'] = 'steer_copy'
    directory = tmp_path / 'my robots: é'
    directory.mkdir()
    path = directory / 'lab_copy.yaml'
    path.write_text(yaml.safe_dump(data))
    suite = spawn([_exe(), 'up', str(path), '--mock'])
    wait_until(lambda: 'executor streaming steer_copy' in suite.output()
               and f'mock bridge for {path}' in suite.output()
               and f"gait planner ready (robot '{path}')" in suite.output(), 90,
               what='the planner, the executor and the mock bridge on the copied file')
    # A request that names no robot plans for the planner's own: the file.
    plan = _gaitctl('plan', '', 'phi1', '--json', '--timeout', '60')
    assert plan.returncode == 0, plan.stdout + plan.stderr
    assert json.loads(plan.stdout)['trajectory']['joint_names'] == ['steer_copy']
    result = _gaitctl('execute', '', 'phi1', '--cycles', '1', '--json', timeout=240)
    assert result.returncode == 0, result.stdout + result.stderr
    assert json.loads(result.stdout)['success'] is True
    assert suite.alive()
    assert 'unknown robot' not in suite.output()


def test_a_second_up_on_the_same_domain_is_refused_and_the_first_keeps_running(
        spawn, ros_domain_id, wait_until):
    first = spawn([_exe(), 'up', 'sim_trikke', '--mock'])
    wait_until(lambda: 'mock bridge for sim_trikke' in first.output(), 90,
               what='the first suite up')
    second = spawn([_exe(), 'up', 'sim_trikke', '--mock'])
    wait_until(lambda: not second.alive(), 60, what='the second gaitctl up to exit')
    out = second.output()
    assert second.popen.returncode == 1, out
    assert f'a gait suite is already running on ROS_DOMAIN_ID {ros_domain_id} (' in out, out
    assert any(name in out for name in SUITE_NAMES), out
    assert 'running; Ctrl-C to stop' not in out and 'mock bridge for' not in out
    assert first.alive()
    listing = _gaitctl('list', 'sim_trikke', '--json', '--timeout', '30')
    assert listing.returncode == 0, listing.stderr
    assert [g['name'] for g in json.loads(listing.stdout)['gaits']] == ['phi1', 'phi2']
    assert first.alive()
