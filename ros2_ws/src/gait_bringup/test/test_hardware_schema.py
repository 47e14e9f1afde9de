"""The hardware section (gait_common.hardware_schema): the files parse, bad ones name the key."""

import copy
from pathlib import Path

from gait_common.hardware_schema import parse_hardware
from gait_common.robot_config import parse_robot
from gait_common.robot_file import RobotConfigError
import pytest
import yaml

ROBOTS = Path(__file__).resolve().parents[1] / 'config' / 'robots'
JOINTS = ('joint1', 'joint2')


def _hw(robot: str) -> dict:
    return yaml.safe_load((ROBOTS / f'{robot}.yaml').read_text())['hardware']


@pytest.mark.parametrize(('robot', 'protocol'), [('lego_pivoting_snake', 'maestro'),
                                                 ('lego_kinematic_snake', 'ssc32'),
                                                 ('vi_snakeboard', 'roboclaw')])
def test_real_robot_files_parse(robot, protocol):
    hw = parse_hardware(_hw(robot), JOINTS)
    assert hw.protocol == protocol
    assert hw.joint_names == JOINTS
    assert hw.command_timeout > 0 and hw.readback_hz > 0


def test_channels_follow_joint_order():
    mapping = _hw('lego_pivoting_snake')
    mapping['channels'] = list(reversed(mapping['channels']))
    hw = parse_hardware(mapping, JOINTS)
    assert [c.joint for c in hw.channels] == list(JOINTS)


def _edit(robot: str, path: list, value) -> dict:
    mapping = copy.deepcopy(_hw(robot))
    target = mapping
    for key in path[:-1]:
        target = target[key]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return mapping


@pytest.mark.parametrize(('robot', 'path', 'value', 'key'), [
    ('lego_pivoting_snake', ['protocol'], 'dynamixel', r'hardware\.protocol: unknown'),
    ('lego_pivoting_snake', ['protocol'], 'mock',
     r'^hardware: unknown key\(s\) baud, channels, maestro and 1 more; allowed: calibrated, '),
    ('lego_pivoting_snake', ['port'], KeyError, r'hardware\.port: missing'),
    ('lego_pivoting_snake', ['port'], '  ', r'hardware\.port'),
    ('lego_pivoting_snake', ['channels', 1, 'channel'], 30,
     r'hardware\.channels\[1\]\.channel: must be in 0\.\.23'),
    ('lego_kinematic_snake', ['channels', 0, 'channel'], 32, r'hardware\.channels\[0\]\.channel'),
    ('lego_pivoting_snake', ['channels', 0, 'min_us'], 2600,
     r'hardware\.channels\[0\]\.min_us: pulse range inverted'),
    ('lego_pivoting_snake', ['channels', 1, 'channel'], 0, r'channels\[1\]\.channel: channel 0 '),
    ('lego_pivoting_snake', ['channels', 1, 'joint'], 'joint1', r'channels\[1\]\.joint'),
    ('lego_pivoting_snake', ['channels', 1, 'joint'], 'elbow', r'unknown joint'),
    ('lego_pivoting_snake', ['channels', 0, 'direction'], 2, r'channels\[0\]\.direction'),
    ('lego_pivoting_snake', ['channels', 0, 'us_per_rad'], -5, r'channels\[0\]\.us_per_rad'),
    ('lego_pivoting_snake', ['channels', 0, 'center_us'], 3000, r'channels\[0\]\.center_us'),
    ('lego_pivoting_snake', ['channels', 0, 'bogus'], 1,
     r'^hardware\.channels\[0\]: unknown key\(s\) bogus; allowed: center_us, channel, '),
    ('lego_pivoting_snake', ['maestro', 'protocol'], 'fast', r'hardware\.maestro\.protocol'),
    ('lego_pivoting_snake', ['baud'], 12345, r'hardware\.baud'),
    ('lego_pivoting_snake', ['command_timeout'], 0, r'hardware\.command_timeout: must be > 0'),
    ('lego_kinematic_snake', ['channels', 0, 'max_us'], 3000, r'channels\[0\]\.min_us'),
    ('vi_snakeboard', ['motors', 0, 'motor'], 3, r'hardware\.motors\[0\]\.motor: must be 1 or 2'),
    ('vi_snakeboard', ['motors', 1, 'address'], 200, r'motors\[1\]\.address'),
    ('vi_snakeboard', ['motors', 1, 'motor'], 1, r'motors\[1\]\.motor: motor 1 at address 128'),
    ('vi_snakeboard', ['motors', 0, 'counts_per_rev'], KeyError,
     r'motors\[0\]\.counts_per_rev: missing'),
    ('vi_snakeboard', ['motors'], [], r'hardware\.motors: missing or empty'),
])
def test_errors_name_the_key(robot, path, value, key):
    with pytest.raises(RobotConfigError, match=key):
        parse_hardware(_edit(robot, path, value), JOINTS)


def test_every_joint_needs_a_channel():
    mapping = _hw('lego_pivoting_snake')
    with pytest.raises(RobotConfigError, match=r'hardware\.channels: no entry drives joint'):
        parse_hardware(mapping, ('joint1', 'joint2', 'joint3'))


def test_port_override():
    hw = parse_hardware(_hw('vi_snakeboard'), JOINTS).with_port('loop://')
    assert hw.port == 'loop://'
    with pytest.raises(RobotConfigError, match='port'):
        hw.with_port('')


def _robot(robot: str) -> dict:
    return yaml.safe_load((ROBOTS / f'{robot}.yaml').read_text())


def test_loading_a_robot_file_validates_its_hardware_section():
    data = _robot('lego_pivoting_snake')
    data['hardware']['channels'][1]['channel'] = 40
    with pytest.raises(RobotConfigError, match=r'^hardware\.channels\[1\]\.channel: must be in '
                                               r'0\.\.23 for maestro, got 40\.$'):
        parse_robot(data)


def test_the_channels_follow_the_joints_base_variable_order():
    data = _robot('lego_pivoting_snake')
    data['joints'][0]['base_variable'], data['joints'][1]['base_variable'] = 'alpha2', 'alpha1'
    config = parse_robot(data)
    assert config.joint_names == ('joint2', 'joint1')
    assert config.hardware.joint_names == ('joint2', 'joint1')
    assert [c.channel for c in config.hardware.channels] == [1, 0]
