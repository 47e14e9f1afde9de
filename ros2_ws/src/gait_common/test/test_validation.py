"""The one set of validation helpers: the same rules in every section of a robot file."""

import math

from gait_common.hardware_schema import parse_hardware
from gait_common.robot_file import RobotConfigError
from gait_common.validation import REQUIRED, Section
import pytest


def _section(data, allowed=('a', 'b', 'sub'), bound=1e6):
    return Section(data, 'top', allowed, bound=bound)


def test_absent_fields_take_their_default_or_are_missing():
    section = _section({'a': 1})
    assert section.number('b', 2.5) == 2.5
    with pytest.raises(RobotConfigError, match=r'^top\.b: missing\.$'):
        section.number('b', REQUIRED)
    assert section.raw('a') == 1


def test_a_null_field_is_a_value_like_any_other():
    with pytest.raises(RobotConfigError, match=r'^top\.a: must be a number, got None\.$'):
        _section({'a': None}).number('a', 1.0)
    with pytest.raises(RobotConfigError, match=r'^top\.a: must be true or false, got None\.$'):
        _section({'a': None}).boolean('a', True)


@pytest.mark.parametrize('value', [None, {}])
def test_an_absent_or_empty_sub_section_has_its_defaults(value):
    data = {} if value is None else {'sub': value}
    assert _section(data).section('sub', ('x',)).integer('x', 7) == 7
    assert _section({'sub': None}).section('sub', ('x',)).integer('x', 7) == 7


@pytest.mark.parametrize('value', [5, 'text', [1, 2], True])
def test_a_sub_section_that_is_not_a_mapping_is_refused(value):
    with pytest.raises(RobotConfigError, match=r'^top\.sub: must be a mapping, got '):
        _section({'sub': value}).section('sub', ('x',))


@pytest.mark.parametrize('value, message', [
    (True, r'must be a number, got True'),
    ('1', r"must be a number, got '1'"),
    (math.inf, r'must be finite, got inf'),
    (math.nan, r'must be finite, got nan'),
    (10 ** 400, r'must be at most 1e\+06 in magnitude, got an integer of about 400 digits'),
    (-2e6, r'must be at most 1e\+06 in magnitude, got -2000000\.0'),
])
def test_numbers_are_numbers_finite_and_bounded(value, message):
    with pytest.raises(RobotConfigError, match=rf'^top\.a: {message}\.$'):
        _section({'a': value}).number('a')


def test_an_integer_bound_is_shown_in_full_and_positive_means_above_zero():
    with pytest.raises(RobotConfigError, match=r'at most 2147483647 in magnitude'):
        _section({'a': 2 ** 40}, bound=2 ** 31 - 1).number('a')
    with pytest.raises(RobotConfigError, match=r'^top\.a: must be > 0, got 0\.$'):
        _section({'a': 0}).number('a', positive=True)


def test_integers_take_integral_floats_only():
    assert _section({'a': 3.0}).integer('a') == 3
    with pytest.raises(RobotConfigError, match=r'^top\.a: must be an integer, got 2\.5\.$'):
        _section({'a': 2.5}).integer('a')


@pytest.mark.parametrize('value', [0, 2, True, '1', None, 1.5])
def test_direction_is_one_or_minus_one(value):
    assert _section({}, ('direction',)).direction() == 1
    assert _section({'direction': -1.0}, ('direction',)).direction() == -1
    with pytest.raises(RobotConfigError, match=r'^top\.direction: must be 1 or -1, got '):
        _section({'direction': value}, ('direction',)).direction()


def test_unknown_keys_are_named_with_the_allowed_ones():
    with pytest.raises(RobotConfigError, match=r'^top: unknown key\(s\) c, d, e and 1 more; '
                                               r'allowed: a, b, sub\.$'):
        _section({'c': 1, 'd': 2, 'e': 3, 'f': 4})


def test_lists_must_be_non_empty():
    assert list(_section({'a': [5, 6]}).items('a')) == [('top.a[0]', 5), ('top.a[1]', 6)]
    for value in ([], 'ab', 3):
        with pytest.raises(RobotConfigError, match=r'^top\.a: must be a non-empty list'):
            list(_section({'a': value}).items('a'))


# The hardware section goes by the same rules (its own helpers once returned {} for None).

_MAESTRO = {'protocol': 'maestro', 'port': 'loop://',
            'channels': [{'joint': 'j1', 'channel': 0, 'center_us': 1500, 'us_per_rad': 600,
                          'min_us': 1000, 'max_us': 2000}]}


def test_a_null_channel_is_refused_like_any_non_mapping():
    data = dict(_MAESTRO, channels=[None])
    with pytest.raises(RobotConfigError,
                       match=r'^hardware\.channels\[0\]: must be a mapping, got NoneType None\.$'):
        parse_hardware(data, ('j1',))


def test_an_empty_controller_block_has_its_defaults_and_a_null_field_is_refused():
    assert parse_hardware(dict(_MAESTRO, maestro=None), ('j1',)).maestro.device_number == 12
    with pytest.raises(RobotConfigError, match=r'^hardware\.baud: must be a number, got None'):
        parse_hardware(dict(_MAESTRO, baud=None), ('j1',))


def test_a_mock_section_takes_only_the_common_keys():
    hardware = parse_hardware({'protocol': 'mock', 'readback_hz': 50}, ('j1',))
    assert hardware.is_mock and hardware.calibrated and hardware.readback_hz == 50.0
    with pytest.raises(RobotConfigError, match=r'^hardware: unknown key\(s\) port; allowed: '
                                               r'calibrated, command_timeout, protocol, '
                                               r'readback_hz\.$'):
        parse_hardware({'protocol': 'mock', 'port': 'loop://'}, ('j1',))
