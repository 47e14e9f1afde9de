"""Gait files beside a user's description file: expressions, polygons, Fourier; bad files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gait_mechanics.chains import chain_text
from gait_mechanics.cli import main
from gait_mechanics.errors import GaitError
from gait_mechanics.gaits import get_gait, library_gaits
from gait_mechanics.registry import load_system
from gait_mechanics.simulate import simulate

GAITS = """system: swim3
gaits:
  - name: circle
    description: circle about the straight shape
    expressions: ['pi/4*cos(t)', 'pi/4*sin(t)']
    moves: x
  - name: box
    polygon: [[-pi/4, -pi/4], [pi/4, -pi/4], [pi/4, pi/4], [-pi/4, pi/4]]
  - name: lobe
    fourier: {a0: [0, 0], a: [[0.7854], [0]], b: [[0], [0.7854]]}
    period: 3.0
"""


@pytest.fixture
def swim3(tmp_path: Path) -> Path:
    path = tmp_path / 'swim3.yaml'
    path.write_text(chain_text(3, 'viscous', system_id='swim3'), encoding='utf-8')
    (tmp_path / 'swim3.gaits.yaml').write_text(GAITS, encoding='utf-8')
    return path


def test_gait_file_is_the_library_of_the_file_system(swim3):
    specs = library_gaits(str(swim3))
    assert [s.name for s in specs] == ['circle', 'box', 'lobe']
    assert specs[2].gait.period == 3.0
    model = load_system(str(swim3))
    # the circle written as expressions and as a Fourier series moves the swimmer alike
    a = simulate(model, get_gait(str(swim3), 'circle')).net
    b = simulate(model, get_gait(str(swim3), 'lobe')).net
    assert np.max(np.abs(a - b)) < 1e-4 * np.max(np.abs(a)) + 1e-9  # 0.7854 ~ pi/4
    box = simulate(model, get_gait(str(swim3), 'box')).net
    assert abs(box[0]) > 1e-3 and abs(box[2]) < 1e-12


def test_gaits_verb_lists_them(swim3, capsys, monkeypatch):
    monkeypatch.setenv('GAIT_SYSTEM_PATH', str(swim3.parent))
    assert main(['gaits', 'swim3', '--json']) == 0
    rec = json.loads(capsys.readouterr().out)
    assert [g['name'] for g in rec['gaits']] == ['circle', 'box', 'lobe']
    assert main(['simulate', 'swim3', 'circle', '--json']) == 0


@pytest.mark.parametrize(('old', 'new', 'expect'), [
    ('system: swim3', 'system: other', ['line 1', 'key system', "'swim3'"]),
    ("'pi/4*sin(t)']", "'pi/4*sin(t'] ", ['line 5', 'gaits[0].expressions', 'expected']),
    ("'pi/4*sin(t)']", "'0.3*t']", ['gaits[0].expressions', 'close']),
    ("[-pi/4, pi/4]]", "[-pi/4]]", ['line 8', 'gaits[1].polygon[3]', 'expected 2 values']),
    ('    period: 3.0', '    period: -3', ['line 11', 'key gaits[2].period', 'period must']),
    ('  - name: box', '  - name: circle', ['gaits[1].name', 'used twice']),
])
def test_bad_gait_files(swim3, old, new, expect):
    gaits = swim3.parent / 'swim3.gaits.yaml'
    assert old in GAITS
    gaits.write_text(GAITS.replace(old, new, 1), encoding='utf-8')
    with pytest.raises(GaitError) as info:
        library_gaits(str(swim3))
    message = str(info.value)
    assert 'swim3.gaits.yaml' in message and '\n' not in message
    for part in expect:
        assert part in message, (part, message)
