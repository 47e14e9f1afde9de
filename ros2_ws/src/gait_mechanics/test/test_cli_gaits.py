"""Tests of the gait verbs of gaitplan: gaits, simulate, plot, figures/docs."""

from __future__ import annotations

import json
from pathlib import Path
import re

import numpy as np
import pytest

from gait_mechanics.cli import main

KEYS = {'system', 'gait', 'cycles', 'method', 'fiber_coordinates', 'net', 'net_matrix',
        'per_cycle', 'zeta', 'I_geo', 'I_dyn', 'rho_final', 'gait_type',
        'min_singular_distance'}


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_gaits_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(capsys, 'gaits', 'snakeboard', '--json')
    assert code == 0
    data = json.loads(out)
    names = [g['name'] for g in data['gaits']]
    assert names[:3] == ['PK_phi1', 'PK_phi2', 'PK_phi3']
    assert data['gaits'][0]['reconstruction'] is True
    assert {'direction', 'sign', 'zero', 'measure', 'gait_class', 'text'} <= set(
        data['gaits'][0]['claim'])
    code, out, _ = _run(capsys, 'gaits', 'floating_snake')
    assert code == 0 and 'phi1' in out and 'square' in out


def test_simulate_json_keys_and_values(capsys: pytest.CaptureFixture[str],
                                       session_model_cache: Path) -> None:
    code, out, _ = _run(capsys, 'simulate', 'snakeboard', 'KD_phi1', '--cycles', '2', '--json')
    assert code == 0
    data = json.loads(out)
    assert set(data) == KEYS
    assert data['fiber_coordinates'] == ['x', 'y', 'theta']
    assert len(data['per_cycle']) == 2
    assert np.asarray(data['net_matrix']).shape == (3, 3)
    assert data['gait_type'] == 'kinodynamic'
    assert isinstance(data['rho_final'], float)
    np.testing.assert_allclose(data['net'], data['per_cycle'][-1])


def test_simulate_expressions_and_full(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(capsys, 'simulate', 'floating_snake', '--expr',
                        'pi*(-1 + 2*cos(t) + sin(t))/4', '--expr',
                        'pi*(1 + 2*cos(t) - sin(t))/4', '--method', 'full', '--json')
    assert code == 0
    data = json.loads(out)
    assert data['rho_final'] is None and data['method'] == 'full'
    _code2, out2, _ = _run(capsys, 'simulate', 'floating_snake', 'phi1', '--json')
    np.testing.assert_allclose(json.loads(out2)['net'], data['net'], atol=1e-8)
    code3, out3, _ = _run(capsys, 'simulate', 'rr_pivot', 'phi1', '--json')
    assert code3 == 0 and json.loads(out3)['fiber_coordinates'] == ['alpha', 'beta', 'gamma']


@pytest.mark.parametrize(('argv', 'match'), [
    (('simulate', 'floating_snake', 'phi9'), 'known: phi1, phi2, square'),
    (('simulate', 'floating_snake', '--expr', 'sin(t)'), 'got 1 expression'),
    (('simulate', 'floating_snake', '--expr', 't', '--expr', 'cos(t)'), 'gap 6.28'),
    (('simulate', 'floating_snake', 'phi1', '--cycles', '0'), 'cycles must be between'),
    (('simulate', 'floating_snake', 'phi1', '--cycles', '100000'), 'cycles must be between'),
    (('simulate', 'floating_snake', 'phi1', '--period', '0'), 'period must be in [0.01, 600]'),
    (('simulate', 'floating_snake', 'phi1', '--period', '-2'), 'period must be in [0.01, 600]'),
    (('simulate', 'trikke', 'phi1', '--period', '1e-300'), 'period must be in [0.01, 600]'),
    (('simulate', 'floating_snake', 'phi1', '--param', 'l'), 'NAME=VALUE'),
    (('simulate', 'floating_snake', 'phi1', '--param', 'zz=1'), 'unknown parameter'),
    (('simulate', 'floating_snake'), 'give a library gait'),
    (('gaits', 'hovercraft'), 'unknown system'),
    (('simulate', 'kinematic_snake', '--expr', '-sin(t)', '--expr', 'sin(t)'),
     'singular set'),
])
def test_bad_input_exits_2_with_one_line(capsys: pytest.CaptureFixture[str],
                                         argv: tuple[str, ...], match: str) -> None:
    code, out, err = _run(capsys, *argv)
    assert code == 2
    assert match in err
    assert len(err.strip().splitlines()) == 1
    assert out == ''


def test_bad_expression_shows_a_caret(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = _run(capsys, 'simulate', 'floating_snake', '--expr', 'sin(t))',
                        '--expr', 'cos(t)')
    assert code == 2
    lines = err.rstrip().splitlines()
    assert "unexpected ')'" in lines[0] and lines[-1].strip() == '^'
    assert lines[-1].index('^') - 4 == 6


def test_plot_writes_files(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / 'h.png'
    code, _, _ = _run(capsys, 'plot', 'floating_snake', '--what', 'height', '--gait', 'phi2',
                      '--out', str(out))
    assert code == 0 and out.stat().st_size > 1000
    out2 = tmp_path / 'p.svg'
    code, _, _ = _run(capsys, 'plot', 'snakeboard', '--what', 'path', '--gait', 'KD_phi1',
                      '--out', str(out2))
    assert code == 0 and out2.read_text().lstrip().startswith('<?xml')
    code, _, err = _run(capsys, 'plot', 'snakeboard', '--what', 'path', '--out',
                        str(tmp_path / 'x.png'))
    assert code == 2 and 'needs a gait' in err
    code, _, err = _run(capsys, 'plot', 'floating_snake', '--out', str(tmp_path / 'x.txt'))
    assert code == 2 and '.png or .svg' in err


def test_docs_table(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _out, _ = _run(capsys, 'docs', '--out', str(tmp_path), '--system', 'trikke',
                         '--no-figures')
    assert code == 0
    text = (tmp_path / 'gaits.md').read_text()
    assert '| trikke | phi1 | purely_dynamic |' in text
    assert 'predicted net motion per cycle' in text


def test_long_simulation_shows_progress_on_stderr_only(capsys: pytest.CaptureFixture[str],
                                                       monkeypatch: pytest.MonkeyPatch,
                                                       session_model_cache: Path) -> None:
    from gait_mechanics.cli import simulate as verb

    code, out, err = _run(capsys, 'simulate', 'snakeboard', 'KD_phi1', '--json')
    assert code == 0 and err == ''  # a short run stays quiet
    # Every run counts as long now: updates at each step of the full integration.
    monkeypatch.setattr(verb.ProgressLine, 'delay', 0.0)
    monkeypatch.setattr(verb.ProgressLine, 'interval', 0.0)
    code, out, err = _run(capsys, 'simulate', 'snakeboard', 'KD_phi1', '--cycles', '3',
                          '--method', 'full', '--json')
    assert code == 0 and json.loads(out)['cycles'] == 3  # stdout: the JSON only
    percents = [int(p) for p in re.findall(r'^simulate: full dynamics +(\d+) %, \d+ s$', err,
                                           flags=re.M)]
    assert len(percents) >= 3 and percents == sorted(percents) and percents[0] == 0
    assert err.splitlines()[-1].startswith('simulate: full simulation 100 %')
