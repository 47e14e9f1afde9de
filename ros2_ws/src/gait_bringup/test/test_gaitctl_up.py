"""gaitctl up's process list and execute's progress bar (no processes started)."""

from gait_bringup.gaitctl._ros import GaitctlError
from gait_bringup.gaitctl.execute import progress_bar
from gait_bringup.gaitctl.up import suite_commands
import pytest


def _names(commands):
    return [(name, argv[0].rsplit('/', 1)[-1]) for name, argv in commands]


def test_simulated_robot_gets_the_mock_bridge_with_its_configuration():
    commands = suite_commands('sim_vi_snakeboard', mock=False, lag=0.05, rate=200.0)
    assert _names(commands) == [('planner', 'planner_node'), ('executor', 'executor_node'),
                                ('mock_bridge', 'mock_bridge_node')]
    for _, argv in commands:
        assert 'robot:=sim_vi_snakeboard' in argv
    assert 'rate_hz:=200.0' in commands[1][1] and 'lag:=0.05' in commands[2][1]


def test_real_robot_gets_the_serial_bridge_and_the_port_override():
    commands = suite_commands('lego_pivoting_snake', mock=False, port='/dev/ttyUSB3')
    assert commands[2][0] == 'servo_bridge'
    assert commands[2][1][-2:] == ['-p', 'port:=/dev/ttyUSB3']
    mocked = suite_commands('lego_pivoting_snake', mock=True, port='/dev/ttyUSB3')
    assert mocked[2][0] == 'mock_bridge' and 'port:=/dev/ttyUSB3' not in mocked[2][1]


def test_record_adds_a_recorder_with_the_output_and_the_robot_file(tmp_path):
    out = str(tmp_path / 'bag')
    commands = suite_commands('sim_trikke', mock=True, record=out)
    assert _names(commands)[-1] == ('recorder', 'recorder_node')
    argv = commands[-1][1]
    assert f'output:={out}' in argv
    assert any(a.startswith('robot_config:=') and a.endswith('sim_trikke.yaml') for a in argv)
    assert 'recorder' not in dict(suite_commands('sim_trikke', mock=True))


def test_unknown_robot_is_refused_with_the_known_ones():
    with pytest.raises(GaitctlError, match='sim_trikke'):
        suite_commands('nope', mock=True)


@pytest.mark.parametrize('progress, filled, text', [
    (0.0, 0, '  0.0%'), (0.5, 15, ' 50.0%'), (1.0, 30, '100.0%'), (7.0, 30, '100.0%'),
    (-1.0, 0, '  0.0%')])
def test_progress_bar(progress, filled, text):
    bar = progress_bar(progress)
    inner = bar[1:bar.index(']')]
    assert len(inner) == 30 and inner.count('#') == filled and set(inner) <= {'#', '.'}
    assert bar.endswith(text)


@pytest.mark.parametrize('option, value, shown', [
    ('--rate', '5000', '--rate 5000 is outside 10..1000 Hz'),
    ('--rate', 'nan', '--rate nan is outside 10..1000 Hz'),
    ('--lag', '-1', '--lag -1 is outside 0..10 s'),
])
def test_rate_and_lag_outside_the_nodes_ranges_are_refused_before_starting(
        option, value, shown, monkeypatch, capsys):
    import argparse
    import subprocess

    from gait_bringup.gaitctl import up

    def no_process(*args, **kwargs):
        raise AssertionError('a process was started')

    monkeypatch.setattr(subprocess, 'Popen', no_process)
    monkeypatch.setattr(up, 'running_suite', lambda: [])
    parser = argparse.ArgumentParser()
    up.register(parser.add_subparsers())
    args = parser.parse_args(['up', 'sim_trikke', '--mock', option, value])
    assert up.up(args) == 1
    assert capsys.readouterr().err.strip() == f'gaitctl up: {shown}'
