"""
scripts/setup on a bad machine: a clear one-line message, never a traceback.

Each case runs the real script with a changed environment: a PATH without cmake or gcc,
an unsupported Python, and no route to the package registry.
"""

from __future__ import annotations

import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[2]
SETUP = ROOT / 'scripts' / 'setup'


def _toolbox(tmp_path: Path, leave_out: set[str]) -> str:
    """Return a PATH with symlinks to the tools setup needs, except ``leave_out``."""
    box = tmp_path / 'bin'
    box.mkdir()
    tools = ['bash', 'env', 'dirname', 'flock', 'mkdir', 'cat', 'sha256sum', 'cut', 'rm',
             'touch', 'grep', 'tail', 'find', 'sort', 'xargs', 'cmake', 'gcc', 'g++']
    for tool in tools:
        found = shutil.which(tool)
        if found and tool not in leave_out:
            (box / tool).symlink_to(found)
    (box / 'python3').symlink_to(sys.executable)
    return str(box)


def _run(env_changes: dict[str, str], tmp_path: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env.pop('ROS_DISTRO', None)
    env['GAIT_VENV'] = str(tmp_path / 'venv')
    env.update(env_changes)
    return subprocess.run(['bash', str(SETUP)], env=env, capture_output=True, text=True,
                          timeout=300, check=False)


def _assert_clear_error(result: subprocess.CompletedProcess[str], *needles: str) -> None:
    assert result.returncode != 0
    assert 'Traceback' not in result.stderr + result.stdout
    message = result.stderr.strip().splitlines()[-1]
    assert message.startswith('setup: error:')
    for needle in needles:
        assert needle in message


@pytest.mark.parametrize(('tool', 'fix'), [('cmake', 'apt-get install cmake'),
                                           ('gcc', 'apt-get install gcc')])
def test_missing_build_tool_names_the_apt_fix(tmp_path: Path, tool: str, fix: str) -> None:
    result = _run({'PATH': _toolbox(tmp_path, {tool})}, tmp_path)
    _assert_clear_error(result, f'{tool} not found', fix)
    assert not (tmp_path / 'venv').exists()


def test_unsupported_python_is_refused(tmp_path: Path) -> None:
    fake = tmp_path / 'python3.9'
    fake.write_text('#!/bin/sh\necho 3.9\n')
    fake.chmod(0o755)
    result = _run({'GAIT_PYTHON': str(fake)}, tmp_path)
    _assert_clear_error(result, 'Python 3.9 is not supported', 'GAIT_PYTHON')


def test_no_registry_gives_a_network_message(tmp_path: Path) -> None:
    # Nothing listens on port 9 of the loopback: pip's index is unreachable.
    result = _run({'PIP_CONFIG_FILE': os.devnull, 'PIP_INDEX_URL': 'http://127.0.0.1:9/simple',
                   'PIP_FIND_LINKS': '', 'PIP_EXTRA_INDEX_URL': '', 'PIP_RETRIES': '0',
                   'PIP_TIMEOUT': '2'}, tmp_path)
    _assert_clear_error(result, 'network', 'package registry')
