"""Bounds of a gait's period, shared by the gaits and the robot-file loader (no sympy)."""

__all__ = ['MAX_PERIOD', 'MIN_PERIOD']

#: Seconds per cycle a gait may have: a 10 ms cycle is beyond any actuator (and far shorter ones
#: overflow the time scaling, omega = 2*pi/period); ten minutes is the longest.
MIN_PERIOD = 0.01
MAX_PERIOD = 600.0
