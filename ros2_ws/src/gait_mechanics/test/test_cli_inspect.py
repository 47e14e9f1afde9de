"""``gaitplan systems`` and ``gaitplan inspect``: JSON keys, values, exit codes."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

from gait_mechanics.catalog import SYSTEM_IDS, available_system_ids
from gait_mechanics.cli import main

KEYS = {'system', 'type', 'fiber', 'fiber_coordinates', 'base_coordinates', 'parameters', 'at',
        'singular', 'A', 'Gamma_bar', 'Sigma', 'integrating_factor', 'height'}


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_inspect_json_floating_snake_matches_printed_form(capsys) -> None:
    code, out, _ = _run(capsys, 'inspect', 'floating_snake', '--at', '0.3,-1.1', '--json')
    assert code == 0
    rec = json.loads(out)
    assert set(rec) == KEYS
    a1, a2 = 0.3, -1.1
    D = 19 + 6 * np.cos(a1) + 2 * np.cos(a1 - a2) + 6 * np.cos(a2)
    A3 = [(5 + 3 * np.cos(a1) + np.cos(a1 - a2)) / D, (5 + np.cos(a1 - a2) + 3 * np.cos(a2)) / D]
    assert np.allclose(rec['A'], [[0, 0], [0, 0], A3], atol=1e-14)
    assert np.allclose(rec['height'], [0, 0, 24 * (np.sin(a1) - np.sin(a2)) / D ** 2])
    assert rec['type'] == 'purely_mechanical' and rec['fiber'] == 'SE(2)'
    assert rec['Gamma_bar'] is None and rec['Sigma'] is None
    assert rec['integrating_factor'] is None and rec['singular'] is False
    assert rec['at'] == [0.3, -1.1] and rec['parameters'] == {'m': 1.0, 'l': 1.0}


def test_inspect_negative_first_value_and_params(capsys) -> None:
    code, out, _ = _run(capsys, 'inspect', 'floating_snake', '--at', '-0.5,1',
                        '--param', 'm=2', '--param', 'l=0.5', '--json')
    assert code == 0
    rec = json.loads(out)
    assert rec['at'] == [-0.5, 1.0] and rec['parameters'] == {'m': 2.0, 'l': 0.5}


@pytest.mark.parametrize('system_id', SYSTEM_IDS)
def test_inspect_every_system(system_id, capsys) -> None:
    if system_id not in available_system_ids():
        pytest.skip(f'catalog module {system_id}.py not present yet')
    at = ','.join(['0.3', '-0.7', '0.9'][:{'trikke': 1, 'four_link_snake': 3}.get(system_id, 2)])
    code, out, _ = _run(capsys, 'inspect', system_id, '--at', at, '--json')
    assert code == 0
    rec = json.loads(out)
    assert set(rec) == KEYS
    lfib, m = len(rec['fiber_coordinates']), len(rec['base_coordinates'])
    assert np.shape(rec['A']) == (lfib, m)
    if m == 2:
        assert np.shape(rec['height']) == (lfib,)
    elif m == 3:
        assert np.shape(rec['height']) == (lfib, 3)
    if rec['type'] in ('mixed', 'purely_dynamic'):
        assert np.shape(rec['Gamma_bar']) == (lfib, 1)
        assert np.shape(rec['Sigma']) == (1, m, m)
        assert isinstance(rec['integrating_factor'], float)


def test_inspect_singular_shape_gives_nulls(capsys) -> None:
    if 'snakeboard' not in available_system_ids():
        pytest.skip('catalog module snakeboard.py not present yet')
    code, out, _ = _run(capsys, 'inspect', 'snakeboard', '--at', f'{np.pi / 2!r},0.2', '--json')
    assert code == 0
    rec = json.loads(out)
    assert rec['singular'] is True
    assert all(rec[k] is None for k in ('A', 'Gamma_bar', 'Sigma', 'integrating_factor',
                                        'height'))


def test_inspect_table(capsys) -> None:
    code, out, _ = _run(capsys, 'inspect', 'floating_snake', '--at', '0.3,0.2')
    assert code == 0
    assert 'purely_mechanical' in out and 'height' in out and 'alpha1=0.3' in out


@pytest.mark.parametrize(('argv', 'pattern'), [
    (['inspect', 'nosuch', '--at', '1,2'],
     "unknown system 'nosuch'; known systems: floating_snake, rr_pivot"),
    (['inspect', 'floating_snake', '--at', '1'], '--at needs 2'),
    (['inspect', 'floating_snake', '--at', '1,2,3'], "--at needs 2 .*'1,2,3'"),
    (['inspect', 'floating_snake', '--at', 'nan,1'], "--at value 'nan' must be finite"),
    (['inspect', 'floating_snake', '--at', '1,-inf'], "--at value '-inf' must be finite"),
    (['inspect', 'floating_snake', '--at', '1,x'], "--at value 'x' is not a number"),
    (['inspect', 'floating_snake', '--at', '1,2', '--param', 'q=1'], "unknown parameter 'q'"),
    (['inspect', 'floating_snake', '--at', '1,2', '--param', 'm=-1'],
     'parameter m must be positive, got -1'),
    (['inspect', 'floating_snake', '--at', '1,2', '--param', 'l=0'],
     'parameter l must be positive, got 0'),
    (['inspect', 'floating_snake', '--at', '1,2', '--param', 'l'], "--param must be NAME=VALUE"),
    (['inspect', 'floating_snake', '--at', '1,2', '--param', 'l=nan'],
     "--param l value 'nan' must be finite"),
    (['inspect', 'floating_snake'], 'required: --at'),
])
def test_bad_input_exit_code_2(argv, pattern, capsys) -> None:
    code, out, err = _run(capsys, *argv)
    assert code == 2
    assert out == ''
    assert re.search(pattern, err), err
    if 'usage' not in err:
        assert len(err.strip().splitlines()) == 1


def test_systems_json(capsys) -> None:
    code, out, _ = _run(capsys, 'systems', '--json')
    assert code == 0
    records = json.loads(out)
    ids = [r['id'] for r in records]
    assert ids == [s for s in SYSTEM_IDS if s in available_system_ids()]
    first = records[0]
    assert first['section'] == '7.1.1' and first['fiber'] == 'SE(2)'
    assert first['base_coordinates'] == ['alpha1', 'alpha2']
    assert first['type'] == 'purely_mechanical'


def test_console_script_exit_code() -> None:
    exe = shutil.which('gaitplan')
    if exe is None:
        pytest.skip('gaitplan console script not on PATH (run through scripts/env)')
    ok = subprocess.run([exe, 'inspect', 'floating_snake', '--at', '0.1,0.2', '--json'],
                        capture_output=True, text=True, env=dict(os.environ), timeout=120)
    assert ok.returncode == 0 and set(json.loads(ok.stdout)) == KEYS
    bad = subprocess.run([exe, 'inspect', 'floating_snake', '--at', 'inf,0'],
                         capture_output=True, text=True, env=dict(os.environ), timeout=120)
    assert bad.returncode == 2 and 'inf' in bad.stderr
