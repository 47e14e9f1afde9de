"""
ROS 2 helpers shared by the suite's nodes: the spin helper (imports rclpy).

The mechanics core never imports this subpackage; it imports rclpy.
"""

from gait_common.ros.spin import spin_node, SteadyMultiThreadedExecutor

__all__ = ['SteadyMultiThreadedExecutor', 'spin_node']
