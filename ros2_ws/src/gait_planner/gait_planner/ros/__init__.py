"""
ROS 2 helpers shared by the suite's nodes (the only part of gait_planner, with *node*.py).

The mechanics core never imports this subpackage; it imports rclpy.
"""

from gait_planner.ros.guard import survive
from gait_planner.ros.qos import SERVICE_QOS
from gait_planner.ros.spin import spin_node, SteadyMultiThreadedExecutor

__all__ = ['SERVICE_QOS', 'SteadyMultiThreadedExecutor', 'spin_node', 'survive']
