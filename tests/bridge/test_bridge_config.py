"""
Bad hardware configurations: configure fails with a message naming the key; the node stays
up, and configures fine once given a good configuration.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from servo_bridge.emulators import MaestroEmulator

pytestmark = pytest.mark.ros

ROBOTS = Path(__file__).resolve().parents[2] / 'ros2_ws' / 'src' / 'gait_bringup' / 'config' / \
    'robots'
CONFIGURE, ACTIVATE = 1, 3  # lifecycle_msgs/Transition ids


def _robot_file(tmp_path: Path, name: str, edit) -> Path:
    data = yaml.safe_load((ROBOTS / 'lego_pivoting_snake.yaml').read_text())
    data['robot'] = name
    edit(data['hardware'])
    path = tmp_path / f'{name}.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


BAD = {
    'bad_protocol': (lambda hw: hw.update(protocol='dynamixel'), 'hardware.protocol'),
    'no_port': (lambda hw: hw.pop('port'), 'hardware.port'),
    'bad_channel': (lambda hw: hw['channels'][1].update(channel=40),
                    'hardware.channels[1].channel'),
    'inverted_pulse': (lambda hw: hw['channels'][0].update(min_us=2400, max_us=600),
                       'hardware.channels[0].min_us'),
}


def test_bad_configurations_fail_naming_the_key(tmp_path, ros_process, probe, wait_until):
    files = {name: _robot_file(tmp_path, name, edit) for name, (edit, _) in BAD.items()}
    bridge = ros_process('servo_bridge', 'servo_bridge_node', '--ros-args',
                         '-p', f'robot:={files["bad_protocol"]}')
    # autostart tried to configure and failed: the log and /diagnostics name the key.
    wait_until(lambda: 'hardware.protocol' in probe.last_diag().get('message', ''), 20,
               what='diagnostics naming hardware.protocol')
    assert 'configure failed' in bridge.output() and 'hardware.protocol' in bridge.output()
    assert probe.last_diag()['level'] == '2'
    assert probe.lifecycle_state() == 'unconfigured'
    for name in ('no_port', 'bad_channel', 'inverted_pulse'):
        key = BAD[name][1]
        assert probe.set_parameter('robot', str(files[name]))
        assert probe.change_state(CONFIGURE) is False
        wait_until(lambda k=key: k in probe.last_diag().get('message', ''), 5,
                   what=f'diagnostics naming {key}')
        assert key in bridge.output()
        assert probe.lifecycle_state() == 'unconfigured'
        assert bridge.alive()
    # A port nobody serves: configure fails naming the port, still alive.
    assert probe.set_parameter('robot', 'lego_pivoting_snake')
    assert probe.set_parameter('port', str(tmp_path / 'no-such-tty'))
    assert probe.change_state(CONFIGURE) is False
    assert 'hardware.port' in probe.last_diag()['message'] or 'no-such-tty' in bridge.output()
    # A good configuration on a live emulator: configure and activate succeed.
    with MaestroEmulator(link=tmp_path / 'maestro') as emu:
        assert probe.set_parameter('port', emu.path)
        assert probe.change_state(CONFIGURE) is True
        assert probe.change_state(ACTIVATE) is True
        assert probe.lifecycle_state() == 'active'
        wait_until(lambda: probe.last_diag().get('link') == 'up', 5, what='link up')
    assert bridge.alive()
