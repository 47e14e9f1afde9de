"""
A serial link lost mid-gait, over DDS with real processes, as a user meets it.

``gaitctl emulate maestro --link PORT``, ``gaitctl up lego_pivoting_snake --port PORT`` and
``gaitctl execute``; the emulator is killed while the gait runs. The goal must abort with a
message naming the port (``gaitctl execute`` exits 1), ``/joint_states`` must not present
echoed commands as the robot's state while the link is down, a new goal must be refused, and
``gaitctl up`` must print the loss and, once the emulator is back, the reconnection; then a
goal runs again.
"""

from __future__ import annotations

import shutil
import signal

import pytest

# Timing-sensitive: these run one at a time on one worker (see conftest.py).
pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.xdist_group('realtime')]

ROBOT = 'lego_pivoting_snake'


def _sec(stamp) -> float:
    return stamp.sec + 1e-9 * stamp.nanosec


def test_a_lost_link_aborts_the_goal_silences_joint_states_and_is_reported(
        tmp_path, spawn, probe, wait_until):
    from gait_interfaces.msg import ExecutorState

    gaitctl = shutil.which('gaitctl')
    assert gaitctl, 'gaitctl is not on PATH (run the tests with scripts/env)'
    port = tmp_path / 'maestro-port'

    def emulate():
        proc = spawn([gaitctl, 'emulate', 'maestro', '--link', str(port)])
        wait_until(port.exists, 20, what='the emulator pty')
        return proc

    def execute(cycles: int):
        return spawn([gaitctl, 'execute', ROBOT, 'phi1', '--cycles', str(cycles),
                      '--period', '3.0'])

    executor_states: list = []
    probe.node.create_subscription(ExecutorState, '/gait_executor/state',
                                   executor_states.append, 10)

    emulator = emulate()
    suite = spawn([gaitctl, 'up', ROBOT, '--port', str(port)])
    wait_until(lambda: probe.last_diag().get('link') == 'up'
               and probe.last_diag().get('lifecycle') == 'active', 60, what='bridge up')
    wait_until(lambda: probe.last_state() is not None, 20, what='/joint_states')

    # A goal runs; the controller goes away mid-gait.
    running = execute(cycles=2)
    wait_until(lambda: executor_states and executor_states[-1].mode
               == ExecutorState.MODE_RUNNING and executor_states[-1].progress > 0.2, 120,
               what='the gait running on the executor')
    emulator.signal(signal.SIGTERM)
    wait_until(lambda: not emulator.alive(), 10, what='the emulator to exit')

    # The goal aborts with a message naming the port; the executor holds.
    wait_until(lambda: not running.alive(), 30, what='gaitctl execute to end')
    out = running.output()
    assert running.popen.returncode == 1, out
    assert f'serial link lost on {port}' in out, out
    assert 'the executor holds' in out, out
    wait_until(lambda: executor_states[-1].mode == ExecutorState.MODE_HOLDING, 10,
               what='the executor holding')

    # While the link is down, a new goal is refused, naming the port.
    wait_until(lambda: probe.last_diag().get('link') == 'down', 10, what='link down')
    assert probe.last_diag()['joint_states_source'] == 'none'
    refused = execute(cycles=1)
    wait_until(lambda: not refused.alive(), 60, what='the refused goal to end')
    out = refused.output()
    assert refused.popen.returncode == 1, out
    assert f'serial link lost on {port}' in out and 'not starting' in out, out

    # The emulator comes back on the same path: the bridge reconnects, gaitctl up says so.
    emulate()
    wait_until(lambda: probe.last_diag().get('link') == 'up', 30, what='link up again')
    wait_until(lambda: f'serial link back on {port}' in suite.output(), 20,
               what='gaitctl up to print the reconnection')
    assert f'serial link lost on {port}' in suite.output(), suite.output()

    # No /joint_states was stamped between the first 'down' and the next 'up' diagnostic
    # (both from the bridge's clock): nothing posed as the robot's state while it was lost.
    down = probe.diag_stamp('link', 'down')
    back = probe.diag_stamp('link', 'up', after=down)
    during = [m.header.frame_id for m in probe.states_stamped_between(down, back)]
    assert during == [], f'{len(during)} /joint_states while the link was down: {during[:3]}'
    wait_until(lambda: any(m.header.frame_id == 'measured' and _sec(m.header.stamp) > back
                           for _, m in list(probe.states)), 10,
               what='measured /joint_states again')

    # A goal runs to its end again, from the joints measured after the reconnection.
    again = execute(cycles=1)
    wait_until(lambda: not again.alive(), 120, what='the goal after the reconnection')
    assert again.popen.returncode == 0, again.output()
    assert suite.alive()
