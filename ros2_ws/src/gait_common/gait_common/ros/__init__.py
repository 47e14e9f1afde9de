"""
ROS 2 helpers shared by the suite's nodes: the spin helper, the callback guard, QoS profiles.

The mechanics core never imports this subpackage; it imports rclpy.
"""

from gait_common.ros.guard import survive
from gait_common.ros.qos import SERVICE_QOS
from gait_common.ros.spin import spin_node, SteadyMultiThreadedExecutor

__all__ = ['SERVICE_QOS', 'SteadyMultiThreadedExecutor', 'spin_node', 'survive']
