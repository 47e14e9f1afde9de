"""
The launch file and ``gaitctl up`` start the same nodes: gait_bringup.suite's choice.

The launch file runs against stand-ins of ``launch``/``launch_ros`` that record what it asks
for (the nodes' package, executable, name and parameters); ``gaitctl up``'s command lines are
parsed back the way ROS reads them (``-r __node:=``, ``-p name:=<YAML value>``).
"""

import ast
import importlib.util
from pathlib import Path
import sys
import types

from gait_bringup.gaitctl.up import suite_commands
from gait_bringup.suite import SUITE_NODES, suite_nodes
from gait_common.robot_config import list_robots
import pytest
import yaml

SRC = Path(__file__).resolve().parents[2]
LAUNCH = SRC / 'gait_bringup' / 'launch' / 'suite.launch.py'
CONFIG_DIR = SRC / 'gait_bringup' / 'config' / 'robots'
OPTIONS = {
    'defaults': {},
    'mock': {'mock': True},
    'port': {'port': '/dev/ttyUSB3'},
    'rates': {'rate': 250.0, 'lag': 0.05},
    'record': {'record': '/tmp/gait bags/run 1'},
    'mock_port_record': {'mock': True, 'port': '/dev/ttyUSB3', 'record': '/tmp/bag'},
}
LAUNCH_ARGUMENTS = {'mock': lambda v: 'true' if v else 'false', 'port': str,
                    'rate': lambda v: ('rate_hz', repr(v)), 'lag': repr, 'record': str}


class _Recorded:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration:
    def __init__(self, name):
        self.name = name

    def perform(self, context):
        return context[self.name]


def _stand_ins() -> dict[str, types.ModuleType]:
    modules = {name: types.ModuleType(name) for name in
               ('launch', 'launch.actions', 'launch.substitutions', 'launch_ros',
                'launch_ros.actions')}
    modules['launch'].LaunchDescription = _Recorded
    modules['launch.actions'].DeclareLaunchArgument = _Recorded
    modules['launch.actions'].OpaqueFunction = _Recorded
    modules['launch.substitutions'].LaunchConfiguration = _LaunchConfiguration
    modules['launch_ros.actions'].Node = _Recorded
    return modules


def _launch(monkeypatch, robot: str, **options) -> list[tuple]:
    """Return (package, executable, name, parameters) of the nodes the launch file starts."""
    for name, module in _stand_ins().items():
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location('suite_launch', LAUNCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    entities = module.generate_launch_description().args[0]
    context = {e.args[0]: e.kwargs.get('default_value') for e in entities
               if 'description' in e.kwargs}
    context['robot'] = robot
    for option, value in options.items():
        converted = LAUNCH_ARGUMENTS[option](value)
        key, text = converted if isinstance(converted, tuple) else (option, converted)
        assert key in context, f'the launch file has no argument {key}'
        context[key] = text
    (function,) = [e.kwargs['function'] for e in entities if 'function' in e.kwargs]
    nodes = function(context)
    out = []
    for node in nodes:
        kw = node.kwargs
        (parameters,) = kw['parameters']
        out.append((kw['package'], kw['executable'], kw['name'], parameters))
    return out


def _up(robot: str, **options) -> list[tuple]:
    """Return (package, executable, name, parameters) of gaitctl up's processes."""
    out = []
    for _, argv in suite_commands(robot, mock=options.pop('mock', False), **options):
        exe = Path(argv[0])
        assert argv[1] == '--ros-args'
        pairs = list(zip(argv[2::2], argv[3::2], strict=True))
        assert all(flag in ('-r', '-p') for flag, _ in pairs), argv
        (name,) = [v.split(':=', 1)[1] for flag, v in pairs if flag == '-r' and
                   v.startswith('__node:=')]
        parameters = {k: yaml.safe_load(v) for k, v in
                      (text.split(':=', 1) for flag, text in pairs if flag == '-p')}
        out.append((exe.parent.name, exe.name, name, parameters))
    return out


def _expected_bridge(robot: str, options: dict) -> str:
    """Return the bridge a robot gets, its file read here (mock protocol or --mock: the twin)."""
    protocol = yaml.safe_load((CONFIG_DIR / f'{robot}.yaml').read_text())['hardware']['protocol']
    return 'mock_bridge' if options.get('mock') or protocol == 'mock' else 'servo_bridge'


@pytest.mark.parametrize('option', sorted(OPTIONS))
@pytest.mark.parametrize('robot', sorted(p.stem for p in CONFIG_DIR.glob('*.yaml')))
def test_launch_file_and_gaitctl_up_start_the_same_nodes(monkeypatch, robot, option):
    options = OPTIONS[option]
    specs = [(n.package, n.executable, n.name, dict(n.parameters))
             for n in suite_nodes(robot, **options)]
    assert _launch(monkeypatch, robot, **options) == specs
    assert _up(robot, **dict(options)) == specs
    names = [name for _, _, name, _ in specs]
    bridge = _expected_bridge(robot, options)
    assert names == ['gait_planner', 'gait_executor', bridge] + \
        (['recorder'] if options.get('record') else [])
    for _, _, name, parameters in specs[:3]:
        assert parameters['robot'] == robot, name
    assert specs[1][3]['rate_hz'] == options.get('rate', 100.0)
    bridge_parameters = specs[2][3]
    if bridge == 'mock_bridge':
        assert bridge_parameters == {'robot': robot, 'lag': options.get('lag', 0.0)}
    else:
        port = {'port': options['port']} if 'port' in options else {}
        assert bridge_parameters == {'robot': robot, **port}
    if options.get('record'):
        assert specs[3][3] == {'output': options['record'],
                               'robot_config': str(CONFIG_DIR.resolve() / f'{robot}.yaml')}


def test_every_shipped_robot_is_covered():
    assert set(list_robots()) >= {p.stem for p in CONFIG_DIR.glob('*.yaml')}


def _entry_points(package: str) -> set[str]:
    tree = ast.parse((SRC / package / 'setup.py').read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and ' = ' in node.value:
            names.add(node.value.split(' = ')[0].strip())
    return names


def test_the_nodes_are_declared_executables_with_the_architectures_names():
    specs = {(n.package, n.executable, n.name)
             for robot in ('sim_trikke', 'lego_pivoting_snake')
             for n in suite_nodes(robot, record='/tmp/bag')}
    assert specs == {('gait_planner', 'planner_node', 'gait_planner'),
                     ('gait_executor', 'executor_node', 'gait_executor'),
                     ('servo_bridge', 'mock_bridge_node', 'mock_bridge'),
                     ('servo_bridge', 'servo_bridge_node', 'servo_bridge'),
                     ('gait_experiments', 'recorder_node', 'recorder')}
    for package, executable, _ in specs:
        assert executable in _entry_points(package), (package, executable)
    assert set(SUITE_NODES) == {name for _, _, name in specs} - {'recorder'}
