"""gaitctl run / list / plan against a planner started by ``gaitctl run`` (separate processes)."""

import json
import os
import shutil
import signal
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


def _children(pid):
    """Return the pids of the direct children of ``pid`` (from /proc)."""
    out = []
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            try:
                with open(f'/proc/{entry}/stat') as f:
                    fields = f.read().rsplit(')', 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry))
    return out


def _alive(pid):
    try:
        with open(f'/proc/{pid}/stat') as f:
            return f.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except OSError:
        return False


def test_up_starts_three_nodes_and_sigterm_stops_them_all(spawn, ros_domain_id, wait_until):
    exe = shutil.which('gaitctl')
    suite = spawn([exe, 'up', 'sim_trikke'])
    wait_until(lambda: len(_children(suite.pid)) == 3, 20, what='three suite processes')
    children = _children(suite.pid)
    listing = _gaitctl('list', 'sim_trikke', '--json', '--timeout', '20')
    assert listing.returncode == 0, listing.stderr
    assert [g['name'] for g in json.loads(listing.stdout)['gaits']] == ['phi1', 'phi2']
    os.kill(suite.pid, signal.SIGTERM)  # gaitctl only, not its process group
    suite.popen.wait(15)
    assert suite.popen.returncode == 0, suite.output()
    assert not [pid for pid in children if _alive(pid)], 'stray suite processes'
    assert 'gaitctl up: stopped.' in suite.output()


def test_up_unknown_robot_fails_with_the_known_ones():
    result = _gaitctl('up', 'no_such_robot')
    assert result.returncode == 1 and 'sim_trikke' in result.stderr
