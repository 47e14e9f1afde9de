"""
The suite's import graph: no cycle between its modules, and the layering of
docs/architecture.md.

The graph comes from ``ast`` over every module of every suite package (``ros2_ws/src/<pkg>/
<pkg>/**.py``; tests and setup.py left out). An import inside a function body is *lazy*: it
counts for the layering rules (it runs sooner or later) but not for cycles (it runs after
every module involved has finished importing). Imports under ``if TYPE_CHECKING:`` never run
and are left out. The rules that depend on what an import pulls in transitively (no sympy in
the light package and the serial bridge) are checked in a fresh interpreter, from
``sys.modules``.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
import json
import os
from pathlib import Path
import subprocess
import sys

import pytest

SRC = Path(__file__).resolve().parents[2] / 'ros2_ws' / 'src'
PACKAGES = ('gait_mechanics', 'gait_common', 'gait_planner', 'gait_executor', 'gait_experiments',
            'servo_bridge', 'gait_bringup')

#: Suite packages each package may import (gait_interfaces is the generated messages).
ALLOWED = {
    'gait_mechanics': set(),
    'gait_common': {'gait_mechanics'},
    'gait_planner': {'gait_mechanics', 'gait_common', 'gait_interfaces'},
    'gait_executor': {'gait_mechanics', 'gait_common', 'gait_interfaces'},
    'gait_experiments': {'gait_mechanics', 'gait_common', 'gait_interfaces'},
    'servo_bridge': {'gait_mechanics', 'gait_common', 'gait_interfaces'},
    'gait_bringup': set(PACKAGES) | {'gait_interfaces'},
}
#: The only gait_mechanics modules that gait_common may import (they import no sympy).
COMMON_MAY_USE = {'gait_mechanics', 'gait_mechanics.catalog', 'gait_mechanics.errors',
                  'gait_mechanics.model', 'gait_mechanics.registry', 'gait_mechanics.timing'}
#: The light modules of gait_mechanics every node package may use (numpy only, no sympy or
#: scipy): interpolation, poses and what they import. The executor and the experiments
#: package use no other; the bridges none other at module level (the mock bridge loads the
#: model when its node starts).
LIGHT_MECHANICS = {'gait_mechanics', 'gait_mechanics.errors', 'gait_mechanics.lie',
                   'gait_mechanics.interpolation', 'gait_mechanics.poses'}
#: Third-party modules the mechanics core may import (besides the standard library).
MECHANICS_THIRD_PARTY = {'numpy', 'scipy', 'sympy', 'matplotlib', 'yaml', 'mujoco'}


@dataclass(frozen=True)
class Edge:
    """One import: ``source`` imports ``target`` (a module name, possibly outside the suite)."""

    source: str
    target: str
    lazy: bool
    line: int


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).parts[1:])  # ros2_ws/src/<pkg>/<pkg>/... -> <pkg>...
    parts[-1] = parts[-1][:-3]
    if parts[-1] == '__init__':
        parts.pop()
    return '.'.join(parts)


def _sources() -> dict[str, Path]:
    modules: dict[str, Path] = {}
    for package in PACKAGES:
        for path in sorted((SRC / package / package).rglob('*.py')):
            modules[_module_name(path)] = path
    return modules


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == 'TYPE_CHECKING') or (
        isinstance(test, ast.Attribute) and test.attr == 'TYPE_CHECKING')


def _imports(tree: ast.AST, module: str, is_package: bool) -> list[tuple[str, bool, int]]:
    """Return (imported module, lazy, line) for every import statement of a module."""
    found: list[tuple[str, bool, int]] = []

    def visit(node: ast.AST, lazy: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child):
                for sub in child.orelse:
                    visit_one(sub, lazy)
                continue
            visit_one(child, lazy)

    def visit_one(node: ast.AST, lazy: bool) -> None:
        if isinstance(node, ast.Import):
            found.extend((alias.name, lazy, node.lineno) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split('.') if is_package else module.split('.')[:-1]
                base = base[:len(base) - node.level + 1]
                prefix = '.'.join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ''
            found.append((prefix, lazy, node.lineno))
            # ``from package import module`` imports the submodule too.
            found.extend((f'{prefix}.{alias.name}', lazy, node.lineno) for alias in node.names)
        else:
            inner = lazy or isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda)
            visit(node, inner)

    visit(tree, False)
    return found


def _graph() -> tuple[dict[str, Path], list[Edge]]:
    modules = _sources()
    edges: list[Edge] = []
    for name, path in modules.items():
        tree = ast.parse(path.read_text(), str(path))
        for target, lazy, line in _imports(tree, name, path.name == '__init__.py'):
            if target.split('.')[0] in PACKAGES and target not in modules:
                continue  # ``from pkg.mod import name``: the name is not a module
            edges.append(Edge(name, target, lazy, line))
    return modules, edges


def _with_parents(edges: list[Edge], modules: dict[str, Path]) -> list[Edge]:
    """Add the packages an import executes on the way (``a.b`` for ``a.b.c``)."""
    out = list(edges)
    for edge in edges:
        parts = edge.target.split('.')
        for i in range(1, len(parts)):
            parent = '.'.join(parts[:i])
            ancestor = edge.source == parent or edge.source.startswith(parent + '.')
            if parent in modules and not ancestor:  # an ancestor is already importing
                out.append(Edge(edge.source, parent, edge.lazy, edge.line))
    return out


def _cycles(nodes: list[str], edges: list[Edge]) -> list[list[str]]:
    """Return the strongly connected components with more than one module (Tarjan)."""
    succ: dict[str, set[str]] = {n: set() for n in nodes}
    for edge in edges:
        if edge.target in succ and edge.target != edge.source:
            succ[edge.source].add(edge.target)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def strongconnect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(succ[v]):
            if w not in index:
                strongconnect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(nodes):
        if v not in index:
            strongconnect(v)
    return found


def _is_ros(module: str) -> bool:
    top = module.split('.')[0]
    return top.startswith(('rcl', 'rmw', 'ament_', 'launch', 'rosbag', 'rosidl')) or \
        top.endswith(('_msgs', '_srvs', '_interfaces'))


def _loaded_by(module: str) -> set[str]:
    code = (f'import json, sys, {module}\n'
            'print(json.dumps(sorted({m.split(".")[0] for m in sys.modules})))\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=120, check=False)
    assert out.returncode == 0, out.stderr[-2000:]
    return set(json.loads(out.stdout.splitlines()[-1]))


# --- the checker checks ----------------------------------------------------------------------


def test_the_graph_sees_lazy_relative_and_submodule_imports() -> None:
    modules, edges = _graph()
    assert len(modules) > 80
    pairs = {(e.source, e.target, e.lazy) for e in edges}
    # module level, absolute: gait_common's robot files need the catalog's ids
    assert ('gait_common.robot_schema', 'gait_mechanics.catalog', False) in pairs
    # inside a function: the mock bridge derives the model only when the node starts
    assert ('servo_bridge.mock_bridge_node', 'gait_mechanics.registry', True) in pairs
    # relative: from .bag.reader import BagReader
    assert ('gait_experiments.analysis', 'gait_experiments.bag.reader', False) in pairs
    # from package import submodule
    assert ('gait_mechanics.model', 'gait_mechanics.cache', False) in pairs
    # under TYPE_CHECKING: never runs, left out
    assert ('gait_mechanics.catalog', 'gait_mechanics.description', False) not in pairs


def test_the_cycle_finder_finds_a_cycle_through_a_package_init() -> None:
    modules = {'p': Path('p/__init__.py'), 'p.a': Path('p/a.py'), 'q.b': Path('q/b.py')}
    edges = [Edge('p', 'p.a', False, 1), Edge('p.a', 'q.b', False, 1),
             Edge('q.b', 'p.a', False, 1)]
    assert _cycles(list(modules), _with_parents(edges, modules)) == [['p', 'p.a', 'q.b']]
    # p.a importing its own package's sibling is no cycle through p
    edges = [Edge('p', 'p.a', False, 1), Edge('p.a', 'p.c', False, 1)]
    modules['p.c'] = Path('p/c.py')
    assert _cycles(list(modules), _with_parents(edges, modules)) == []


# --- the rules ---------------------------------------------------------------------------------


def test_no_import_cycle_between_modules() -> None:
    modules, edges = _graph()
    eager = [e for e in _with_parents(edges, modules) if not e.lazy]
    cycles = _cycles(list(modules), eager)
    assert not cycles, f'module-level import cycles: {cycles}'


@pytest.mark.parametrize('package', PACKAGES)
def test_package_imports_only_the_suite_packages_below_it(package: str) -> None:
    _, edges = _graph()
    bad = sorted({f'{e.source}:{e.line} imports {e.target}' for e in edges
                  if e.source.split('.')[0] == package
                  and e.target.split('.')[0] in set(PACKAGES) | {'gait_interfaces'}
                  and e.target.split('.')[0] not in ALLOWED[package] | {package}})
    assert not bad, '\n'.join(bad)


def test_mechanics_imports_no_ros_and_only_its_numeric_libraries() -> None:
    _, edges = _graph()
    allowed = set(sys.stdlib_module_names) | MECHANICS_THIRD_PARTY | {'gait_mechanics'}
    bad = sorted({f'{e.source}:{e.line} imports {e.target}' for e in edges
                  if e.source.startswith('gait_mechanics')
                  and (e.target.split('.')[0] not in allowed or _is_ros(e.target))})
    assert not bad, '\n'.join(bad)


def test_common_uses_only_the_light_modules_of_mechanics() -> None:
    _, edges = _graph()
    bad = sorted({f'{e.source}:{e.line} imports {e.target}' for e in edges
                  if e.source.startswith('gait_common')
                  and (e.target.split('.')[0] in {'sympy', 'scipy', 'matplotlib'}
                       or (e.target.startswith('gait_mechanics')
                           and e.target not in COMMON_MAY_USE))})
    assert not bad, '\n'.join(bad)


def test_the_light_mechanics_modules_import_only_each_other_and_numpy() -> None:
    _, edges = _graph()
    bad = sorted({f'{e.source}:{e.line} imports {e.target}' for e in edges
                  if e.source in LIGHT_MECHANICS
                  and ((e.target.startswith('gait_mechanics') and e.target not in LIGHT_MECHANICS)
                       or e.target.split('.')[0] in {'sympy', 'scipy', 'matplotlib'})})
    assert not bad, '\n'.join(bad)


@pytest.mark.parametrize('package', ['gait_executor', 'gait_experiments', 'servo_bridge'])
def test_node_packages_use_only_the_light_mechanics_modules(package: str) -> None:
    _, edges = _graph()
    bad = sorted({f'{e.source}:{e.line} imports {e.target}' for e in edges
                  if e.source.split('.')[0] == package and e.target.startswith('gait_mechanics')
                  and e.target not in LIGHT_MECHANICS
                  and not (package == 'servo_bridge' and e.lazy)})
    assert not bad, '\n'.join(bad)


def test_planning_is_ros_free() -> None:
    # The planner (gait_planner.planner) and its planning* modules; the nodes are planner_node*.
    _, edges = _graph()
    bad = sorted({f'{e.source}:{e.line} imports {e.target}' for e in edges
                  if (e.source == 'gait_planner.planner'
                      or e.source.startswith('gait_planner.planning')) and _is_ros(e.target)})
    assert not bad, '\n'.join(bad)


@pytest.mark.parametrize('module', ['gait_common.robot_config', 'gait_common.ros',
                                    'servo_bridge.bridge_node', 'gait_executor.executor_node',
                                    'gait_bringup.gaitctl', 'gait_mechanics.poses',
                                    'servo_bridge.mock_bridge_node'])
def test_light_modules_pull_in_no_sympy(module: str) -> None:
    loaded = _loaded_by(module)
    assert module.split('.')[0] in loaded
    assert 'sympy' not in loaded, f'importing {module} imports sympy'
    if module.startswith(('gait_mechanics', 'gait_executor')):
        assert 'scipy' not in loaded, f'importing {module} imports scipy'


def test_loading_a_robot_file_pulls_in_no_sympy() -> None:
    """
    The serial bridge and the executor validate their robot file against its system: that
    reads the compiled model's metadata (the cache is warm after set-up), never sympy.
    """
    code = ('import json, sys\n'
            'from gait_common.robot_config import load_robot\n'
            'config = load_robot("lego_pivoting_snake")\n'
            'assert config.joints, config\n'
            'print(json.dumps(sorted({m.split(".")[0] for m in sys.modules})))\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=120, check=False)
    assert out.returncode == 0, out.stderr[-2000:]
    loaded = set(json.loads(out.stdout.splitlines()[-1]))
    assert 'gait_mechanics' in loaded and 'sympy' not in loaded, sorted(loaded)


def test_loading_a_robot_file_of_a_users_system_pulls_in_no_sympy(tmp_path: Path) -> None:
    """
    A robot file naming a description file (relative to itself) is checked against the
    file's base variables and parameters read from its YAML: no derivation, no sympy, even
    with a cold cache.
    """
    from gait_mechanics.chains import chain_text

    (tmp_path / 'snake5.yaml').write_text(chain_text(5, 'wheeled'))
    limits = '{position: [-3, 3], velocity: 10, acceleration: 100}'
    joints = ''.join(f'  - {{name: j{i}, base_variable: alpha{i}, limits: {limits}}}\n'
                     for i in range(1, 5))
    robot = tmp_path / 'snake5_robot.yaml'
    robot.write_text('robot: snake5_robot\nsystem: snake5.yaml\njoints:\n' + joints
                     + 'hardware: {protocol: mock}\n')
    code = ('import json, sys\n'
            'from gait_common.robot_config import load_robot\n'
            f'config = load_robot({str(robot)!r})\n'
            'assert config.system_id == "wheeled_chain5", config\n'
            'print(json.dumps(sorted({m.split(".")[0] for m in sys.modules})))\n')
    env = {**os.environ, 'GAIT_PLANNER_CACHE': str(tmp_path / 'empty_cache')}
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=120, check=False, cwd='/', env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    loaded = set(json.loads(out.stdout.splitlines()[-1]))
    assert 'gait_mechanics' in loaded and 'sympy' not in loaded, sorted(loaded)
    assert not (tmp_path / 'empty_cache').exists()  # nothing derived
