"""gaitplan on input its computations cannot take: one line on stderr and exit code 2."""

from __future__ import annotations

import math
from pathlib import Path
import re

import pytest

from gait_mechanics.cli import main
from gait_mechanics.errors import ModelError
from gait_mechanics.model import load_model


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert 'Traceback' not in err
    return lines[0]


@pytest.mark.parametrize('argv', [
    ('inspect', 'snakeboard', '--at', '0,0', '--param', 'L=1e300'),
    ('inspect', 'snakeboard', '--at', '0,0', '--param', 'M=1e200'),
    ('simulate', 'snakeboard', 'KD_phi1', '--param', 'L=1e300'),
])
def test_parameters_out_of_the_float_range(capsys: pytest.CaptureFixture[str],
                                           session_model_cache: Path,
                                           argv: tuple[str, ...]) -> None:
    code, out, err = _run(capsys, *argv)
    assert code == 2 and out == ''
    line = _one_line(err)
    assert line.startswith('error: snakeboard: the parameter values (')
    assert 'floating-point range' in line


def test_load_model_refuses_overflowing_parameters(session_model_cache: Path) -> None:
    with pytest.raises(ModelError, match=r'\(L=1e\+300\)'):
        load_model('snakeboard', {'L': 1e300})
    assert load_model('snakeboard', {'L': 2.0}).parameters['L'] == 2.0


def test_plot_into_an_unwritable_place(capsys: pytest.CaptureFixture[str],
                                       session_model_cache: Path, tmp_path: Path) -> None:
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a directory')
    for what, name in (('height', 'x.png'), ('connection', 'y.svg')):
        target = blocker / name
        code, out, err = _run(capsys, 'plot', 'snakeboard', '--what', what, '--out', str(target))
        assert code == 2 and out == ''
        assert _one_line(err).startswith(f"error: cannot write the figure '{target}': ")


def test_docs_into_an_unwritable_place(capsys: pytest.CaptureFixture[str],
                                       session_model_cache: Path, tmp_path: Path) -> None:
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a directory')
    code, _, err = _run(capsys, 'docs', '--out', str(blocker / 'docs'), '--system', 'trikke',
                        '--no-figures')
    assert code == 2
    assert _one_line(err).startswith(f"error: cannot write '{blocker / 'docs' / 'gaits.md'}'")


def test_unusable_cache_directory(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                  monkeypatch: pytest.MonkeyPatch) -> None:
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a directory')
    monkeypatch.setenv('GAIT_PLANNER_CACHE', str(blocker / 'cache'))
    code, out, err = _run(capsys, 'inspect', 'pivoting_snake', '--at', '0.1,0.2')
    assert code == 2 and out == ''
    line = _one_line(err)
    assert line.startswith(f"error: cannot write the model cache in '{blocker / 'cache'}': ")
    assert 'GAIT_PLANNER_CACHE' in line


def test_simulate_refuses_a_gait_with_a_pole(capsys: pytest.CaptureFixture[str],
                                             session_model_cache: Path) -> None:
    """0.001*tan(t) is finite at every sample but has poles at pi/2 and 3 pi/2."""
    code, out, err = _run(capsys, 'simulate', 'snakeboard', '--expr', '0.001*tan(t)',
                          '--expr', '0.5*sin(t)')
    assert code == 2 and out == ''
    first = err.splitlines()[0]
    found = re.search(r'value is unbounded near t = ([0-9.]+) \(a pole\)', first)
    assert found, first
    assert float(found.group(1)) == pytest.approx(math.pi / 2, abs=1e-5)
