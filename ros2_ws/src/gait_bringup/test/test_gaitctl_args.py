"""gaitctl's argument parsing: option values that start with '-' (direction goals, expressions)."""

import pytest

from gait_bringup.gaitctl import build_parser, DASH_VALUE_OPTIONS, main
from gait_mechanics.cli.dispatch import join_dash_values


def _parse(*argv):
    return build_parser().parse_args(join_dash_values(list(argv), DASH_VALUE_OPTIONS))


@pytest.mark.parametrize('verb', ['plan', 'execute'])
def test_negative_direction_goal_and_expression_are_values(verb):
    args = _parse(verb, 'sim_snakeboard', '--direction', '-theta')
    assert args.direction == '-theta'
    args = _parse(verb, 'sim_rr_pivot', '--expr', '-0.5*sin(t)', '--expr', '0.5*cos(t)')
    assert args.expr == ['-0.5*sin(t)', '0.5*cos(t)']


def test_without_joining_argparse_takes_the_value_for_an_option():
    # The reference: argparse alone refuses ``--direction -x``.
    with pytest.raises(SystemExit):
        build_parser().parse_args(['plan', 'sim_snakeboard', '--direction', '-x'])


def test_usage_errors_return_2_and_help_returns_0(capsys):
    assert main(['plan']) == 2
    assert 'ROBOT|SYSTEM' in capsys.readouterr().err
    assert main(['--help']) == 0


@pytest.mark.parametrize(('argv', 'needle'), [
    # Beyond the uint32 field: serialising the request raised deep in rclpy.
    (['plan', 'R', 'G', '--cycles', '99999999999999999999'],
     "argument --cycles: must be between 1 and 4294967295, got '99999999999999999999'"),
    # Negative: clamped to 0 before, so the planner answered 'got 0'.
    (['plan', 'R', 'G', '--cycles', '-1', '--timeout', '1'],
     "argument --cycles: must be between 1 and 4294967295, got '-1'"),
    (['execute', 'R', 'G', '--cycles', '0'], 'argument --cycles: must be between 1 and'),
    (['plan', 'R', 'G', '--planner', 'bad name!', '--timeout', '1'],
     "argument --planner: 'bad name!' is not a valid ROS node name: topic name must not "
     'contain characters other than'),
    (['list', '--planner', '/a//b', '--timeout', '1'],
     "argument --planner: '/a//b' is not a valid ROS node name"),
    (['stop', '--executor', 'x y', '--timeout', '1'],
     "argument --executor: 'x y' is not a valid ROS node name"),
    (['plan', 'R', 'G', '--timeout', 'nan'],
     "argument --timeout: must be a number of seconds in (0, 1e+09], got 'nan'"),
    (['record', '--duration', '-1'],
     "argument --duration: must be a number of seconds in (0, 1e+09], got '-1'"),
    (['record', '--max-split-duration', '0'], 'argument --max-split-duration: must be'),
    (['record', 'bad!topic', '--duration', '1'],
     "argument TOPIC: 'bad!topic' is not a valid ROS topic name"),
    (['replay', 'BAG', '--start', 'nan'], 'argument --start: must be a number of seconds'),
    (['replay', 'BAG', '--topics', 'a b'], "argument --topics: 'a b' is not a valid ROS topic"),
    (['analyze', 'BAG', '--cycles', '0'], 'argument --cycles: must be between 1 and'),
])
def test_values_outside_what_the_verb_can_take_are_usage_errors(argv, needle, capsys,
                                                                tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # where a default bag would go: nothing may be created
    assert main(argv) == 2
    assert not any(tmp_path.iterdir())
    err = capsys.readouterr().err
    assert 'Traceback' not in err
    last = err.strip().splitlines()[-1]  # argparse: the usage, then one error line
    assert last.startswith(f'gaitctl {argv[0]}: error: ') and needle in last, err


def test_gait_request_keeps_the_cycles_as_given():
    from gait_bringup.gaitctl.plan import gait_request

    args = _parse('plan', 'sim_snakeboard', 'KD_phi1', '--cycles', '4294967295')
    assert gait_request(args).cycles == 4294967295


def _bag(tmp_path):
    from gait_experiments.bag import BagWriter, default_message, suite_typestore

    path = tmp_path / 'bag'
    msg = default_message('sensor_msgs/msg/JointState', name=['a'])
    data = bytes(suite_typestore().serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
    with BagWriter(path) as bag:
        topic = bag.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
        bag.write(topic, 1_700_000_000_000_000_000, data)
    return path


@pytest.mark.parametrize(('extra', 'needle'), [
    (['--remap', '/joint_states:=bad!name'],
     "remap '/joint_states:=bad!name': 'bad!name' is not a valid topic name: topic name must "
     "not contain characters other than alphanumerics, '_', '~', '{', or '}'."),
    (['--remap', 'abc'], "remap 'abc' is not of the form /from:=/to."),
    (['--rate', '0'], 'rate must be in [0.001, 1000], got 0.0.'),
    (['--clock', '1e-300'], 'clock_frequency must be in [0.01, 10000] Hz, got 1e-300.'),
])
def test_replay_arguments_are_checked_before_replaying(tmp_path, capsys, extra, needle):
    assert main(['replay', str(_bag(tmp_path)), *extra]) == 2
    err = capsys.readouterr().err
    assert err.strip() == f'gaitctl replay: {needle}'
