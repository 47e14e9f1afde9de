"""gaitctl run / list / plan against a planner started by ``gaitctl run`` (separate processes)."""

import json
import shutil
import subprocess
import sys

import pytest

pytestmark = pytest.mark.ros


def _gaitctl(*args, timeout=60):
    exe = shutil.which('gaitctl')
    argv = [exe, *args] if exe else [sys.executable, '-m', 'gait_bringup.gaitctl', *args]
    return subprocess.run(argv, capture_output=True, text=True, timeout=timeout)


def test_run_unknown_executable_lists_the_package_executables():
    result = _gaitctl('run', 'gait_planner', 'no_such_exe')
    assert result.returncode == 1
    assert 'planner_node' in result.stderr


def test_run_starts_the_planner_and_list_and_plan_talk_to_it(spawn, ros_domain_id):
    exe = shutil.which('gaitctl')
    assert exe, 'gaitctl is not on PATH (run the tests with scripts/env)'
    planner = spawn([exe, 'run', 'gait_planner', 'planner_node', '--ros-args',
                     '-p', 'robot:=sim_trikke'])
    listing = _gaitctl('list', '--json', '--timeout', '20')
    assert listing.returncode == 0, listing.stderr
    data = json.loads(listing.stdout)
    assert 'trikke' in data['systems'] and 'sim_trikke' in data['robots']
    bad = _gaitctl('plan', 'sim_trikke', 'no_such_gait', '--json', '--timeout', '20')
    answer = json.loads(bad.stdout)
    assert bad.returncode == 1 and answer['success'] is False and answer['message']
    text = _gaitctl('plan', 'no_such_system', 'g', '--timeout', '20')
    assert text.returncode == 1 and "unknown system 'no_such_system'" in text.stderr
    assert planner.alive()
