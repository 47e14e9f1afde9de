"""
Every Python package's imports are declared in its package.xml; no python3-* key goes unused.

Reference: the import statements themselves (``ast`` over each package's sources, imports
inside functions included, launch files too), mapped to rosdep keys. A module of another ROS
package must be a ``<depend>``/``<exec_depend>``; a third-party module its ``python3-*`` key.
Test sources count for ``<test_depend>``.
"""

from __future__ import annotations

import ast
from pathlib import Path
import sys
import xml.etree.ElementTree as ET

import pytest

SRC = Path(__file__).resolve().parents[2] / 'ros2_ws' / 'src'
PACKAGES = ('gait_mechanics', 'gait_common', 'gait_planner', 'gait_executor', 'gait_experiments',
            'servo_bridge', 'gait_bringup')

#: Third-party modules and their rosdep keys.
PYTHON_KEYS = {
    'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'sympy': 'python3-sympy',
    'matplotlib': 'python3-matplotlib', 'yaml': 'python3-yaml', 'serial': 'python3-serial',
    'rosbags': 'python3-rosbags-pip', 'pytest': 'python3-pytest',
    'hypothesis': 'python3-hypothesis', 'mujoco': 'python3-mujoco-pip',
}
#: Modules that come with a declared key under another name.
PROVIDED_BY = {'ament_flake8': 'ament_flake8', 'ament_pep257': 'ament_pep257',
               'launch': 'launch', 'launch_ros': 'launch_ros',
               'ament_index_python': 'ament_index_python'}


def _imports(files: list[Path]) -> set[str]:
    names: set[str] = set()
    for path in files:
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names.update(alias.name.split('.')[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split('.')[0])
    return names


def _declared(package: str) -> tuple[set[str], set[str]]:
    root = ET.parse(SRC / package / 'package.xml').getroot()
    run = {e.text.strip() for tag in ('depend', 'exec_depend') for e in root.iter(tag)}
    test = {e.text.strip() for e in root.iter('test_depend')}
    return run, test


def _needed(package: str, modules: set[str]) -> set[str]:
    ros = {p.name for p in SRC.iterdir() if (p / 'package.xml').is_file()}
    keys = set()
    for module in modules - set(sys.stdlib_module_names) - {package, '__future__'}:
        if module in PYTHON_KEYS:
            keys.add(PYTHON_KEYS[module])
        elif module in PROVIDED_BY:
            keys.add(PROVIDED_BY[module])
        elif module in ros or module.endswith(('_msgs', '_srvs', '_interfaces')) or \
                module.startswith('rcl'):
            keys.add(module)
        else:
            raise AssertionError(f'{package}: import of {module!r} has no known rosdep key')
    return keys


@pytest.mark.parametrize('package', PACKAGES)
def test_runtime_imports_are_declared_and_python_keys_are_used(package: str) -> None:
    run, _ = _declared(package)
    sources = [p for p in (SRC / package).rglob('*.py')
               if 'test' not in p.relative_to(SRC / package).parts[:1]
               and p.relative_to(SRC / package) != Path('setup.py')]
    needed = _needed(package, _imports(sources))
    missing = needed - run
    assert not missing, f'{package}/package.xml does not declare {sorted(missing)}'
    unused = {k for k in run if k.startswith('python3-')} - needed
    assert not unused, f'{package}/package.xml declares unused {sorted(unused)}'


@pytest.mark.parametrize('package', PACKAGES)
def test_test_imports_are_declared(package: str) -> None:
    run, test = _declared(package)
    needed = _needed(package, _imports(sorted((SRC / package / 'test').rglob('*.py'))))
    # Other suite packages are reached through the workspace the tests run in (a
    # test_depend on gait_bringup from gait_planner would be a colcon cycle).
    suite = set(PACKAGES) | {'gait_interfaces'}
    missing = needed - run - test - suite
    assert not missing, f'{package}/package.xml does not declare {sorted(missing)} for tests'


def test_every_python_package_is_checked() -> None:
    python_packages = {p.parent.name for p in SRC.glob('*/setup.py')}
    assert python_packages == set(PACKAGES)


def test_launch_files_are_among_the_checked_sources() -> None:
    launch = _imports(sorted((SRC / 'gait_bringup' / 'launch').glob('*.py')))
    assert {'launch', 'launch_ros', 'gait_common'} <= launch
    run, _ = _declared('gait_bringup')
    assert {'launch', 'launch_ros', 'gait_common'} <= run
