"""
What every node package of the gait suite shares, without sympy.

:mod:`gait_common.robot_config` finds and loads the robot files, validated against the one
schema (:mod:`gait_common.robot_schema` with :mod:`gait_common.hardware_schema`, through the
helpers of :mod:`gait_common.validation`); :mod:`gait_common.ros` holds the nodes' spin helper
(it imports rclpy).
"""
