"""Geometric-mechanics core and gait planner node."""
