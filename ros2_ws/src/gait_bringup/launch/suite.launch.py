"""
Launch the gait suite for one robot on a full ROS 2 install (what ``gaitctl up`` does here).

    ros2 launch gait_bringup suite.launch.py robot:=sim_vi_snakeboard
    ros2 launch gait_bringup suite.launch.py robot:=lego_pivoting_snake mock:=true
    ros2 launch gait_bringup suite.launch.py robot:=vi_snakeboard port:=/dev/ttyACM1
    ros2 launch gait_bringup suite.launch.py robot:=/path/to/my_robot.yaml mock:=true

Starts ``gait_planner``, ``gait_executor`` and the bridge: ``mock_bridge_node`` (the digital
twin) when the robot's hardware protocol is ``mock`` or ``mock:=true``, else the serial bridge
``servo_bridge_node`` (``port`` overrides the robot file's port). ``robot`` is an id or a robot
file's path; the nodes get a path as its absolute path, so they load that very file.
"""

from pathlib import Path

from gait_common.robot_config import is_robot_path, load_robot
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def _nodes(context, *args, **kwargs):
    robot = LaunchConfiguration('robot').perform(context)
    mock = LaunchConfiguration('mock').perform(context).lower() in ('1', 'true', 'yes')
    port = LaunchConfiguration('port').perform(context)
    rate = float(LaunchConfiguration('rate_hz').perform(context))
    lag = float(LaunchConfiguration('lag').perform(context))
    config = load_robot(robot)
    ref = str(Path(robot).resolve()) if is_robot_path(robot) else config.robot
    nodes = [
        Node(package='gait_planner', executable='planner_node', name='gait_planner',
             output='screen', parameters=[{'robot': ref}]),
        Node(package='gait_executor', executable='executor_node', name='gait_executor',
             output='screen', parameters=[{'robot': ref, 'rate_hz': rate}]),
    ]
    if mock or config.is_mock:
        nodes.append(Node(package='servo_bridge', executable='mock_bridge_node',
                          name='mock_bridge', output='screen',
                          parameters=[{'robot': ref, 'lag': lag}]))
    else:
        params = {'robot': ref}
        if port:
            params['port'] = port
        nodes.append(Node(package='servo_bridge', executable='servo_bridge_node',
                          name='servo_bridge', output='screen', parameters=[params]))
    return nodes


def generate_launch_description():
    """Return the launch description (arguments robot, mock, port, rate_hz, lag)."""
    return LaunchDescription([
        DeclareLaunchArgument('robot', description='robot configuration id or file path'),
        DeclareLaunchArgument('mock', default_value='false',
                              description='use the mock bridge for a real robot'),
        DeclareLaunchArgument('port', default_value='',
                              description='serial port override for the real bridge'),
        DeclareLaunchArgument('rate_hz', default_value='100.0',
                              description='executor command rate (Hz)'),
        DeclareLaunchArgument('lag', default_value='0.0',
                              description='mock bridge actuator lag (s)'),
        OpaqueFunction(function=_nodes),
    ])
