"""
Faults between the bridge node and a Maestro emulator: watchdog, estop, vanishing port,
corrupted replies. The node must stay alive through all of them.
"""

from __future__ import annotations

import math
import time

import pytest

from servo_bridge.emulators import MaestroEmulator
from servo_bridge.protocols import maestro as mp

# Timing-sensitive: these run one at a time on one worker (see conftest.py).
pytestmark = [pytest.mark.ros, pytest.mark.xdist_group('realtime')]

ROBOT = 'lego_pivoting_snake'
COMMAND_TIMEOUT = 0.25   # hardware.command_timeout of the robot file
READBACK_HZ = 20.0       # hardware.readback_hz: the link thread's longest tick


def _start(ros_process, probe, wait_until, emu):
    link = emu.path
    bridge = ros_process('servo_bridge', 'servo_bridge_node', '--ros-args',
                         '-p', f'robot:={ROBOT}', '-p', f'port:={link}')
    wait_until(lambda: probe.last_diag().get('link') == 'up'
               and probe.last_diag().get('lifecycle') == 'active', 20, what='bridge active')
    return bridge


def _target_frames(emu):
    with emu.lock:
        return [(t, f.command.targets) for t, f in emu.log
                if isinstance(f.command, mp.SetMultipleTargets)]


def test_watchdog_holds_then_estop_latches(tmp_path, ros_process, probe, wait_until):
    with MaestroEmulator(link=tmp_path / 'maestro-port') as emu:
        bridge = _start(ros_process, probe, wait_until, emu)
        probe.stream(0.8, lambda t: [0.4 * math.sin(2 * math.pi * t), 0.2])
        wait_until(lambda: probe.last_diag().get('watchdog_tripped') == 'true', 3,
                   what='watchdog on /diagnostics')
        frames = _target_frames(emu)
        # The last frame is the hold; the one before it the last streamed command. The hold
        # follows within command_timeout + one tick (+ scheduling slack on a loaded machine).
        (t_cmd, _), (t_hold, held) = frames[-2], frames[-1]
        assert COMMAND_TIMEOUT * 0.9 <= t_hold - t_cmd <= COMMAND_TIMEOUT + 1 / READBACK_HZ + 0.15
        # Held: the servos' targets are where they were; nothing else is written.
        time.sleep(0.3)
        assert _target_frames(emu)[-1][0] == t_hold
        assert [s.target for s in emu.servos[:2]] == list(held)
        assert probe.last_diag()['message'].startswith('watchdog')
        # Commands resume the stream; an estop holds and ignores later commands.
        probe.stream(0.3, lambda t: [0.1, 0.1])
        wait_until(lambda: probe.last_diag().get('watchdog_tripped') == 'false', 3,
                   what='watchdog cleared')
        from std_srvs.srv import Trigger
        response = probe.call(Trigger, '/servo_bridge/estop', Trigger.Request())
        assert response.success
        before = [s.target for s in emu.servos[:2]]
        probe.stream(0.4, lambda t: [-0.5, -0.5])
        assert [s.target for s in emu.servos[:2]] == before
        assert probe.last_diag()['estop'] == 'true'
        assert bridge.alive()


def test_vanishing_port_and_corrupted_replies(tmp_path, ros_process, probe, wait_until):
    with MaestroEmulator(link=tmp_path / 'maestro-port') as emu:
        bridge = _start(ros_process, probe, wait_until, emu)
        probe.stream(0.4, lambda t: [0.2, 0.0])
        emu.vanish()
        probe.stream(0.5, lambda t: [0.25, 0.0])
        wait_until(lambda: probe.last_diag().get('link') == 'down', 5,
                   what='link down on /diagnostics')
        diag = probe.last_diag()
        assert diag['level'] == '2' and diag['message'].startswith('link down')
        assert int(diag['disconnects']) >= 1
        assert bridge.alive()
        assert probe.lifecycle_state() == 'active'
        time.sleep(0.5)
        emu.restore()
        # Reconnects when the port returns, and the stream resumes on the new pty.
        probe.stream(1.0, lambda t: [0.3, -0.1])
        wait_until(lambda: probe.last_diag().get('link') == 'up', 5, what='link up again')
        assert int(probe.last_diag()['reconnects']) >= 1
        probe.stream(0.5, lambda t: [0.3, -0.1])
        assert emu.positions_us()[0] == pytest.approx(1500 + 636.62 * 0.3, abs=1.0)
        wait_until(lambda: probe.last_state().header.frame_id == 'measured', 3,
                   what='measured joint states again')
        # Corrupted and dropped reply bytes are counted, never fatal.
        emu.faults.corrupt_rate = 0.5
        emu.faults.drop_rate = 0.05
        probe.stream(1.0, lambda t: [0.3, -0.1])
        wait_until(lambda: int(probe.last_diag().get('protocol_errors', 0))
                   + int(probe.last_diag().get('timeouts', 0)) > 0, 3,
                   what='errors counted on /diagnostics')
        emu.faults.corrupt_rate = emu.faults.drop_rate = 0.0
        probe.stream(0.5, lambda t: [0.3, -0.1])
        wait_until(lambda: probe.last_diag().get('message') == 'link up', 3, what='healthy')
        assert bridge.alive()


def test_a_mute_controller_stops_joint_states_until_it_answers_again(tmp_path, ros_process,
                                                                    probe, wait_until):
    port = tmp_path / 'maestro-port'
    with MaestroEmulator(link=port) as emu:
        bridge = _start(ros_process, probe, wait_until, emu)
        probe.stream(0.4, lambda t: [0.2, 0.0])
        wait_until(lambda: probe.last_state() is not None
                   and probe.last_state().header.frame_id == 'measured', 5,
                   what='measured joint states')
        # The port stays open but the controller stops answering (powered off, say).
        emu.faults.mute = True
        probe.stream(1.0, lambda t: [0.25, 0.0])
        wait_until(lambda: probe.last_diag().get('answering') == 'false', 10,
                   what='not answering on /diagnostics')
        assert probe.last_diag()['link'] == 'up'
        assert probe.last_diag()['joint_states_source'] == 'none'
        wait_until(lambda: f'serial link lost on {port}: the controller stopped answering'
                   in bridge.output(), 10, what='the loss in the log')
        emu.faults.mute = False
        probe.stream(1.0, lambda t: [0.25, 0.0])
        wait_until(lambda: probe.last_diag().get('answering') == 'true', 10,
                   what='answering again')
        wait_until(lambda: f'serial link back on {port}' in bridge.output(), 10,
                   what='the return in the log')
        # Nothing stamped between the first 'not answering' and the next 'answering'
        # diagnostic (the bridge's clock) posed as the robot's state; then measured again.
        mute = probe.diag_stamp('answering', 'false')
        back = probe.diag_stamp('answering', 'true', after=mute)
        during = [m.header.frame_id for m in probe.states_stamped_between(mute, back)]
        assert during == [], f'{len(during)} /joint_states while mute: {during[:3]}'
        wait_until(lambda: probe.last_state().header.frame_id == 'measured'
                   and probe.last_state().header.stamp.sec + 1e-9
                   * probe.last_state().header.stamp.nanosec > back, 5,
                   what='measured joint states again')
        assert bridge.alive()


def test_sigterm_while_streaming_holds_the_servos_and_exits_cleanly(tmp_path, ros_process,
                                                                   probe, wait_until):
    import signal
    import threading

    with MaestroEmulator(link=tmp_path / 'maestro-port') as emu:
        bridge = _start(ros_process, probe, wait_until, emu)
        streaming = threading.Thread(
            target=probe.stream, args=(1.5, lambda t: [0.5 * math.sin(2 * math.pi * t), 0.3]),
            daemon=True)
        streaming.start()
        time.sleep(0.8)
        before = len(_target_frames(emu))
        bridge.signal(signal.SIGTERM)
        wait_until(lambda: not bridge.alive(), 10, what='the bridge to exit on SIGTERM')
        streaming.join(5.0)
        assert bridge.popen.returncode == 0, bridge.output()
        frames = _target_frames(emu)
        t_hold, held = frames[-1]
        # The last frame is the hold, written after the SIGTERM: the targets become the
        # measured positions (one read-back old at most), and the servos stay there.
        assert len(frames) > before, 'no frame written after the SIGTERM'
        time.sleep(0.3)
        assert _target_frames(emu)[-1][0] == t_hold
        assert [s.target for s in emu.servos[:2]] == list(held)
        position = [s.position for s in emu.servos[:2]]
        # 0.5 rad * 2 pi rad/s over one read-back period (1 / READBACK_HZ), in quarter-us.
        bound = 4 * 636.62 * 0.5 * 2 * math.pi / READBACK_HZ
        assert max(abs(h - p) for h, p in zip(held, position, strict=True)) < bound
