"""
The nodes of the gait suite for a robot: one choice, shared by the launch file and gaitctl up.

:func:`suite_nodes` validates the robot file (every section, the hardware one included) and
returns the nodes to start as :class:`NodeSpec` records: ``gait_planner`` and
``gait_executor``, then the bridge (``mock_bridge`` – the digital twin – when the robot's
protocol is ``mock`` or a mock bridge is asked for, else the serial bridge ``servo_bridge``
with the port override), and a ``recorder`` when a bag directory is given.
``launch/suite.launch.py`` turns them into ``launch_ros`` Node actions,
``gaitctl up`` into processes; neither chooses anything itself.

A robot given as a file path reaches the nodes as its absolute path (so they load that very
file), a robot id as the id.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from gait_common.robot_config import is_robot_path, load_robot
from gait_common.twin_schema import twin_model

__all__ = ['BRIDGE_NODES', 'SUITE_NODES', 'NodeSpec', 'is_true', 'suite_nodes']

#: The bridges' node names: the serial bridge and the mock bridge (digital twin).
BRIDGE_NODES: tuple[str, ...] = ('mock_bridge', 'servo_bridge')
#: Node names of a running suite (besides an optional recorder).
SUITE_NODES: tuple[str, ...] = ('gait_planner', 'gait_executor', *BRIDGE_NODES)


@dataclass(frozen=True)
class NodeSpec:
    """
    One node of the suite.

    :ivar role: The process's short name in messages (``planner``, ``executor``,
        ``mock_bridge``, ``servo_bridge``, ``recorder``).
    :ivar package: The ROS package of the executable.
    :ivar executable: The console script (``lib/<package>/<executable>``).
    :ivar name: The ROS node name.
    :ivar parameters: The node's ROS parameters (str, float or bool values).
    """

    role: str
    package: str
    executable: str
    name: str
    parameters: Mapping[str, str | float | bool]


def is_true(text: str) -> bool:
    """Return True for a launch argument's true value (``true``, ``1``, ``yes``; any case)."""
    return text.strip().lower() in ('1', 'true', 'yes')


def suite_nodes(robot: str, *, mock: bool = False, port: str = '', lag: float = 0.0,
                rate: float = 100.0, record: str = '', twin: str = '') -> list[NodeSpec]:
    """
    Return the suite's nodes for a robot (an id or a robot file's path).

    :param mock: Use the mock bridge even for a real robot.
    :param port: The serial port override of the real bridge ('' = the file's; not passed to
        the mock bridge).
    :param lag: The mock bridge's actuator lag (s).
    :param twin: The mock bridge's twin, reduced or mujoco ('' = the robot file's).
    :param rate: The executor's command rate (Hz).
    :param record: A bag directory: add a recorder of the suite topics ('' = none).
    :raises RobotConfigError: On an unknown robot or an invalid file (naming the file and key).
    """
    config = load_robot(robot)
    ref = str(Path(robot).resolve()) if is_robot_path(robot) else config.robot
    nodes = [
        NodeSpec('planner', 'gait_planner', 'planner_node', 'gait_planner', {'robot': ref}),
        NodeSpec('executor', 'gait_executor', 'executor_node', 'gait_executor',
                 {'robot': ref, 'rate_hz': float(rate)}),
    ]
    if mock or config.is_mock:
        mock_parameters: dict[str, str | float | bool] = {'robot': ref, 'lag': float(lag)}
        if twin:
            mock_parameters['twin'] = twin_model(twin, 'twin')
        nodes.append(NodeSpec('mock_bridge', 'servo_bridge', 'mock_bridge_node', 'mock_bridge',
                              mock_parameters))
    else:
        parameters: dict[str, str | float | bool] = {'robot': ref}
        if port:
            parameters['port'] = config.hardware.with_port(port).port
        nodes.append(NodeSpec('servo_bridge', 'servo_bridge', 'servo_bridge_node',
                              'servo_bridge', parameters))
    if record:
        nodes.append(NodeSpec('recorder', 'gait_experiments', 'recorder_node', 'recorder',
                              {'output': record,
                               'robot_config': str(Path(str(config.path)).resolve())}))
    return nodes
