"""The launch file parses and names only executables the packages' setup.py files declare."""

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[2]
LAUNCH = SRC / 'gait_bringup' / 'launch' / 'suite.launch.py'


def _entry_points(package: str) -> set[str]:
    tree = ast.parse((SRC / package / 'setup.py').read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and ' = ' in node.value:
            names.add(node.value.split(' = ')[0].strip())
    return names


def _node_calls(tree: ast.AST) -> list[dict[str, str]]:
    calls = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, 'id', '') == 'Node':
            kw = {k.arg: k.value.value for k in node.keywords
                  if isinstance(k.value, ast.Constant)}
            calls.append(kw)
    return calls


def test_launch_file_parses_and_defines_generate_launch_description():
    tree = ast.parse(LAUNCH.read_text())
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert 'generate_launch_description' in functions


def test_launch_file_names_only_declared_executables():
    calls = _node_calls(ast.parse(LAUNCH.read_text()))
    assert {(c['package'], c['executable']) for c in calls} == {
        ('gait_planner', 'planner_node'), ('gait_executor', 'executor_node'),
        ('servo_bridge', 'mock_bridge_node'), ('servo_bridge', 'servo_bridge_node')}
    for call in calls:
        assert call['executable'] in _entry_points(call['package']), call


def test_launch_file_node_names_match_the_architecture():
    names = {c['name'] for c in _node_calls(ast.parse(LAUNCH.read_text()))}
    assert names == {'gait_planner', 'gait_executor', 'mock_bridge', 'servo_bridge'}
