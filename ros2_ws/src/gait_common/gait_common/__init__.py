"""
What every node package of the gait suite shares, without sympy.

:mod:`gait_common.robot_config` loads and validates the robot files (joints, planner and
hardware sections); :mod:`gait_common.ros` holds the nodes' spin helper (it imports rclpy).
"""
