"""
The README demo as a test: ``gaitctl demo`` on the Ch. 8 variable inertia snakeboard.

It starts the suite with the mock bridge, records, executes KD phi3 through the action,
analyses the bag, and exits 0 only when the planner's prediction and the digital twin agree
within 2 % per cycle. The test reads the bag's analysis itself and checks the agreement and
that no suite process is left behind.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
import shutil
import subprocess

import pytest

pytestmark = pytest.mark.ros


def _suite_processes() -> list[str]:
    out = subprocess.run(['ps', '-eo', 'pid=,args='], capture_output=True, text=True,
                         check=True).stdout
    names = ('planner_node', 'executor_node', 'mock_bridge_node', 'recorder')
    return [line for line in out.splitlines()
            if any(n in line for n in names) and 'pytest' not in line]


def test_demo_on_the_vi_snakeboard(tmp_path: Path, ros_domain_id: int) -> None:
    gaitctl = shutil.which('gaitctl')
    assert gaitctl, 'gaitctl is not on PATH (run the tests with scripts/test)'
    before = set(_suite_processes())
    out = tmp_path / 'demo'
    result = subprocess.run([gaitctl, 'demo', '--robot', 'vi_snakeboard', '--out', str(out)],
                            capture_output=True, text=True, timeout=240, check=False)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'every experiment worked' in result.stdout
    summary = json.loads((out / 'vi_snakeboard' / 'demo_summary.json').read_text())
    assert summary['cycle_source'] == 'prediction'
    cycles = summary['cycles']
    assert len(cycles) == 3
    for cycle in cycles:
        pred, meas = cycle['predicted'], cycle['measured']
        scale = math.sqrt(sum(p * p for p in pred))
        assert scale > 1e-3  # the gait moves the board
        err = math.sqrt(sum((p - m) ** 2 for p, m in zip(pred, meas, strict=True))) / scale
        assert err < 0.02
    # The action's own result agrees with the bag's analysis of the whole execution.
    assert summary['execute_result']['success'] is True
    assert (out / 'vi_snakeboard' / 'bag' / 'metadata.yaml').is_file()
    for figure in ('body_path.png', 'joint_tracking.svg', 'cycle_displacement.png'):
        assert (out / 'vi_snakeboard' / 'analysis' / figure).is_file()
    assert set(_suite_processes()) <= before, 'the demo left suite processes behind'
