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
