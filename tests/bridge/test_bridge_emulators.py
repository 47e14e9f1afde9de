"""
Bridge node and emulator over a pty: commands in, bytes out, read-back in /joint_states.

The emulator runs in this process (a thread serving a pty); ``servo_bridge_node`` runs as a
separate process on the test's ROS domain and opens the emulator's pty through a symlink.
The expected joint angles are computed here from the emulator's own state through the robot
file's calibration (independently of the bridge's mapping code).
"""

from __future__ import annotations

import math

from gait_common.robot_config import robot_path
import pytest
from servo_bridge.emulators import MaestroEmulator, RoboclawEmulator, Ssc32Emulator
import yaml

# Timing-sensitive: these run one at a time on one worker (see conftest.py).
pytestmark = [pytest.mark.ros, pytest.mark.xdist_group('realtime')]

CASES = {
    # robot, emulator factory, joint angle of the emulator's state, read-back resolution
    'maestro': ('lego_pivoting_snake', lambda link: MaestroEmulator(link=link),
                lambda emu: [(us - 1500.0) / 636.62 for us in emu.positions_us()[:2]],
                0.25 / 636.62),
    'ssc32': ('lego_kinematic_snake', lambda link: Ssc32Emulator(link=link),
              lambda emu: [(emu.position_us(c) - 1500.0) / 636.62 for c in (0, 1)],
              10.0 / 636.62),
    'roboclaw': ('vi_snakeboard', lambda link: RoboclawEmulator(link=link, baud=38400),
                 lambda emu: [c / (1440 * 2.0 / (2 * math.pi)) for c in emu.encoders()],
                 2 * math.pi / 2880),
}


@pytest.mark.parametrize('protocol', list(CASES))
def test_commands_reach_the_emulator_and_read_back(protocol, tmp_path, ros_process, probe,
                                                   wait_until):
    robot, make, angles, resolution = CASES[protocol]
    link = tmp_path / f'{protocol}-port'
    # The robot's own file, with a reply timeout generous enough that a loaded 2-core CI
    # machine cannot turn a late (but correct) reply into a protocol error: this test is
    # about a clean link, the fault tests cover slow and corrupted replies.
    config = yaml.safe_load(robot_path(robot).read_text())
    config['hardware']['reply_timeout'] = 1.0
    robot_file = tmp_path / f'{robot}.yaml'
    robot_file.write_text(yaml.safe_dump(config))
    with make(link) as emu:
        bridge = ros_process('servo_bridge', 'servo_bridge_node', '--ros-args',
                             '-p', f'robot:={robot_file}', '-p', f'port:={link}')
        wait_until(lambda: probe.last_diag().get('link') == 'up'
                   and probe.last_diag().get('lifecycle') == 'active', 20,
                   what='bridge active with link up')
        assert probe.last_diag()['protocol'] == protocol

        def gait(t: float) -> list[float]:
            return [0.3 * math.sin(2 * math.pi * t / 1.5), -0.2 * math.sin(math.pi * t / 1.5)]

        probe.stream(1.5, gait)
        final = gait(1.5)
        probe.stream(0.6, lambda t: final)
        # The emulator ended where the commands went (within its read-back resolution).
        assert angles(emu) == pytest.approx(final, abs=0.01 + resolution)
        # /joint_states is the emulator's read-back, marked as measured.
        wait_until(lambda: probe.last_state() is not None
                   and abs(probe.last_state().position[0] - angles(emu)[0]) <= 2 * resolution,
                   5, what='joint states matching the emulator')
        state = probe.last_state()
        assert state.header.frame_id == 'measured'
        assert list(state.name) == ['joint1', 'joint2']
        assert list(state.position) == pytest.approx(angles(emu), abs=2 * resolution + 1e-6)
        # Every command frame went out as one write; replies arrived without errors.
        diag = probe.last_diag()
        assert int(diag['commands_received']) > 50
        assert int(diag['protocol_errors']) == 0 and int(diag['crc_errors']) == 0
        assert float(diag['readback_rate_hz']) > 0
        assert emu.frames > 50
        assert bridge.alive()
        assert emu.internal_errors == []
