"""The launch file parses and takes its nodes from gait_bringup.suite."""

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[2]
LAUNCH = SRC / 'gait_bringup' / 'launch' / 'suite.launch.py'


def test_launch_file_parses_and_defines_generate_launch_description():
    tree = ast.parse(LAUNCH.read_text())
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert 'generate_launch_description' in functions


def test_launch_file_chooses_nothing_itself():
    """Its nodes are gait_bringup.suite's (test_suite_nodes runs it against gaitctl up)."""
    tree = ast.parse(LAUNCH.read_text())
    imported = {(n.module, a.name) for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)
                for a in n.names}
    assert ('gait_bringup.suite', 'suite_nodes') in imported
    literals = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)}
    assert not literals & {'planner_node', 'executor_node', 'mock_bridge_node',
                           'servo_bridge_node', 'recorder_node'}
