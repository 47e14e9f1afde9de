"""
gait_mechanics stands alone: no module of it imports ROS or another package of the suite.

Each check runs in a fresh interpreter (``python -c``) and reads ``sys.modules`` after the
imports, so imports made by imported modules count too. The light modules that the node
packages use (the catalog's id list for the robot files, the verb dispatcher for gaitctl)
must not even import sympy.
"""

from __future__ import annotations

import json
from pathlib import Path
import pkgutil
import subprocess
import sys

PACKAGE_DIR = Path(__file__).resolve().parents[1] / 'gait_mechanics'
#: Top-level modules that none of gait_mechanics' imports may load.
FORBIDDEN = ('rclpy', 'rcl_interfaces', 'launch', 'launch_ros', 'ament_index_python',
             'gait_common', 'gait_planner', 'gait_executor', 'gait_experiments', 'gait_interfaces',
             'servo_bridge', 'gait_bringup', 'rosbags')
LIGHT = ('gait_mechanics', 'gait_mechanics.catalog', 'gait_mechanics.errors',
         'gait_mechanics.cli', 'gait_mechanics.cli.dispatch')


def _all_modules() -> list[str]:
    names = ['gait_mechanics']
    for info in pkgutil.walk_packages([str(PACKAGE_DIR)], prefix='gait_mechanics.'):
        names.append(info.name)
    return sorted(names)


def _loaded_after_import(modules: list[str] | tuple[str, ...]) -> set[str]:
    """Import ``modules`` in a fresh interpreter; return the top-level names then loaded."""
    code = ('import importlib, json, sys\n'
            f'for name in {list(modules)!r}:\n'
            '    importlib.import_module(name)\n'
            'print(json.dumps(sorted({m.split(".")[0] for m in sys.modules})))\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=300, check=False)
    assert out.returncode == 0, out.stderr[-2000:]
    return set(json.loads(out.stdout.splitlines()[-1]))


def test_the_walk_finds_every_module() -> None:
    modules = _all_modules()
    for expected in ('gait_mechanics.lie', 'gait_mechanics.reduction.momentum',
                     'gait_mechanics.catalog.vi_snakeboard', 'gait_mechanics.cli.simulate',
                     'gait_mechanics.gaits.library_mixed', 'gait_mechanics.plotting'):
        assert expected in modules
    assert len(modules) >= 40


def test_importing_every_module_imports_no_ros_and_no_other_suite_package() -> None:
    loaded = _loaded_after_import(_all_modules())
    assert 'sympy' in loaded and 'gait_mechanics' in loaded  # the imports did run
    assert not loaded & set(FORBIDDEN), sorted(loaded & set(FORBIDDEN))


def test_the_light_modules_import_no_sympy_nor_numpy() -> None:
    loaded = _loaded_after_import(LIGHT)
    assert not loaded & {'sympy', 'numpy', 'scipy', 'matplotlib', *FORBIDDEN}, sorted(loaded)
