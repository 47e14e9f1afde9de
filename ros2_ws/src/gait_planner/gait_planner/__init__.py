"""Gait planning (no ROS) and the gait planner node (the ROS adapter)."""
