"""``gaitplan cache``: --warm compiles every catalog system once; a second run derives none."""

from __future__ import annotations

import os
from pathlib import Path
import subprocess
import sys

from gait_mechanics.catalog import available_system_ids


def _gaitplan(*args: str, cache: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, GAIT_PLANNER_CACHE=str(cache))
    return subprocess.run([sys.executable, '-c', 'import sys; from gait_mechanics.cli import '
                           'main; sys.exit(main(sys.argv[1:]))', *args],
                          capture_output=True, text=True, env=env, timeout=300, check=False)


def test_warm_compiles_every_system_then_nothing_is_derived_again(tmp_path: Path) -> None:
    first = _gaitplan('cache', '--warm', cache=tmp_path)
    assert first.returncode == 0, first.stderr
    assert 'every catalog system compiled' in first.stdout
    listing = _gaitplan('cache', cache=tmp_path)
    assert f'{len(available_system_ids())} compiled model(s)' in listing.stdout
    second = _gaitplan('cache', '--warm', '--quiet', cache=tmp_path)
    assert second.returncode == 0, second.stderr
    assert second.stdout == ''  # --quiet prints only systems that had to be derived
