"""
Launch the gait suite for one robot on a full ROS 2 install (what ``gaitctl up`` does here).

    ros2 launch gait_bringup suite.launch.py robot:=sim_vi_snakeboard
    ros2 launch gait_bringup suite.launch.py robot:=lego_pivoting_snake mock:=true
    ros2 launch gait_bringup suite.launch.py robot:=vi_snakeboard port:=/dev/ttyACM1
    ros2 launch gait_bringup suite.launch.py robot:=/path/to/my_robot.yaml mock:=true
    ros2 launch gait_bringup suite.launch.py robot:=sim_trikke record:=/tmp/bag

Starts the nodes :func:`gait_bringup.suite.suite_nodes` chooses (``gaitctl up`` starts the
same): ``gait_planner``, ``gait_executor`` and the bridge: ``mock_bridge_node`` (the digital
twin) when the robot's hardware protocol is ``mock`` or ``mock:=true``, else the serial bridge
``servo_bridge_node`` (``port`` overrides the robot file's port), and with ``record`` a
recorder writing the suite topics to that bag directory. ``robot`` is an id or a robot file's
path; the nodes get a path as its absolute path, so they load that very file.
"""

from gait_bringup.suite import is_true, suite_nodes
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def _nodes(context, *args, **kwargs):
    def value(name):
        return LaunchConfiguration(name).perform(context)

    nodes = suite_nodes(value('robot'), mock=is_true(value('mock')), port=value('port'),
                        rate=float(value('rate_hz')), lag=float(value('lag')),
                        record=value('record'), twin=value('twin'))
    return [Node(package=node.package, executable=node.executable, name=node.name,
                 output='screen', parameters=[dict(node.parameters)]) for node in nodes]


def generate_launch_description():
    """Return the launch description (arguments robot, mock, port, rate_hz, lag, twin, record)."""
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
        DeclareLaunchArgument('twin', default_value='',
                              description="mock bridge twin: reduced or mujoco (empty: the "
                                          "robot file's)"),
        DeclareLaunchArgument('record', default_value='',
                              description='also record the suite topics into a rosbag2 bag '
                                          'at this directory (empty: no recorder)'),
        OpaqueFunction(function=_nodes),
    ])
