"""The hardware section refuses non-finite and oversized numbers, and never echoes long values."""

import copy
from pathlib import Path

from gait_common.hardware_schema import parse_hardware
from gait_common.robot_file import RobotConfigError
from hypothesis import given, settings, strategies as st
import pytest
import yaml

ROBOTS = Path(__file__).resolve().parents[1] / 'config' / 'robots'
JOINTS = ('joint1', 'joint2')


def _hw(robot: str) -> dict:
    return yaml.safe_load((ROBOTS / f'{robot}.yaml').read_text())['hardware']


def _edit(robot: str, path: list, value) -> dict:
    mapping = copy.deepcopy(_hw(robot))
    target = mapping
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    return mapping


@pytest.mark.parametrize(('robot', 'path', 'value', 'message'), [
    ('lego_pivoting_snake', ['channels', 0, 'us_per_rad'], float('inf'),
     r'^hardware\.channels\[0\]\.us_per_rad: must be finite, got inf\.$'),
    ('lego_pivoting_snake', ['channels', 0, 'us_per_rad'], float('nan'),
     r'^hardware\.channels\[0\]\.us_per_rad: must be finite'),
    ('vi_snakeboard', ['motors', 0, 'zero_offset'], float('inf'),
     r'^hardware\.motors\[0\]\.zero_offset: must be finite'),
    ('vi_snakeboard', ['motors', 0, 'zero_offset'], 10 ** 400,
     r'^hardware\.motors\[0\]\.zero_offset: must be at most 2147483647 in magnitude, got an '
     r'integer of about 400 digits\.$'),
    ('vi_snakeboard', ['motors', 0, 'gear_ratio'], 1e300,
     r'^hardware\.motors\[0\]\.gear_ratio: must be at most 2147483647'),
    ('lego_pivoting_snake', ['protocol'], 'p' * 100_000,
     r"^hardware\.protocol: unknown protocol 'p+\.\.\.p+'; expected one of maestro"),
    ('lego_pivoting_snake', ['channels', 1, 'joint'], 'j' * 100_000,
     r"^hardware\.channels\[1\]\.joint: unknown joint 'j+\.\.\.j+'; joints: joint1, joint2\.$"),
    ('lego_pivoting_snake', ['x' * 10_000], 1,
     r"^hardware: unknown key\(s\) 'x+\.\.\.x+'; allowed: baud, calibrated, channels, "),
])
def test_numbers_are_finite_and_bounded_and_values_are_elided(robot, path, value, message):
    with pytest.raises(RobotConfigError, match=message) as info:
        parse_hardware(_edit(robot, path, value), JOINTS)
    assert len(str(info.value)) < 300


_VALUES = st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=200) | \
    st.lists(st.integers(), max_size=3) | st.dictionaries(st.text(max_size=5), st.integers(),
                                                          max_size=2)
_FIELDS = [['protocol'], ['port'], ['baud'], ['command_timeout'], ['readback_hz'],
           ['reply_timeout'], ['calibrated'], ['channels', 0, 'channel'],
           ['channels', 0, 'center_us'], ['channels', 1, 'us_per_rad'],
           ['channels', 1, 'min_us'], ['channels', 0, 'direction'], ['channels', 0, 'joint'],
           ['maestro', 'device_number'], ['maestro', 'crc'], ['channels', 1], ['maestro']]


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(_FIELDS), _VALUES)
def test_fuzzed_fields_give_a_config_or_one_short_error(path, value):
    try:
        parse_hardware(_edit('lego_pivoting_snake', path, value), JOINTS)
    except RobotConfigError as exc:
        assert '\n' not in str(exc) and len(str(exc)) < 300, str(exc)
