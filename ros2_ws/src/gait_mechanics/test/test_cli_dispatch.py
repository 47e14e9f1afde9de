"""The verb dispatcher shared by gaitplan and gaitctl."""

import argparse
import sys

from gait_mechanics.cli.dispatch import join_dash_values, run


def test_only_the_named_options_are_joined_and_double_dash_values_are_left():
    argv = ['plan', '--direction', '-x', '--other', '-y', '--expr', '--flag', '--direction']
    assert join_dash_values(argv, ('--direction', '--expr')) == [
        'plan', '--direction=-x', '--other', '-y', '--expr', '--flag', '--direction']


def _parser(func):
    parser = argparse.ArgumentParser(prog='t')
    sub = parser.add_subparsers(dest='verb', required=True)
    verb = sub.add_parser('go')
    verb.add_argument('--at')
    verb.set_defaults(func=func)
    return parser


def test_run_returns_the_verb_code_and_maps_interrupts_and_broken_pipes(monkeypatch):
    monkeypatch.setattr(sys, 'stdout', sys.stdout)  # run() points stdout at devnull on EPIPE
    seen = []
    assert run(_parser(lambda a: seen.append(a.at) or 3), ['go', '--at', '-1,2'], ('--at',)) == 3
    assert seen == ['-1,2']

    def interrupted(_args):
        raise KeyboardInterrupt

    def broken(_args):
        raise BrokenPipeError

    assert run(_parser(interrupted), ['go']) == 130
    assert run(_parser(broken), ['go']) == 0
    assert run(_parser(lambda a: 0), ['nope']) == 2
