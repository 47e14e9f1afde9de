"""
Gait planning for a robot or a bare system: the pure logic behind the planner node.

No ROS here (the node in :mod:`gait_planner.planner_node` is a thin adapter). A
:class:`Planner`, made with the node's :class:`PlannerOverrides`, turns a :class:`PlanRequest`
(the fields of gait_interfaces/GaitRequest) plus the current joint state into a :class:`Plan`
(joint trajectory knots with positions, velocities and accelerations, the approach from the
current joints, and the core's prediction of the body motion), or raises a :class:`PlanError`
whose message says what is wrong and how to fix it.

This module is the planning API (import from here); the pieces live in
:mod:`gait_planner.planner` (the planner and its caches), :mod:`gait_planner.planning_records`
(the records), :mod:`gait_planner.planning_targets` (robot files and systems),
:mod:`gait_planner.planning_trajectory` (period, checks, knots),
:mod:`gait_planner.planning_approach` (joints, approach and departure) and
:mod:`gait_planner.planning_prediction` (the predicted motion).
"""

from __future__ import annotations

from gait_planner.planner import BoundedCache, Planner, PlannerCaches
from gait_planner.planning_prediction import body_velocity_from_twist, VELOCITY_TOL
from gait_planner.planning_records import (elide, GaitChoice, GaitListing, GaitSummary,
                                           MeasuredMotion, MESSAGE_LIMIT, Plan, PlanError,
                                           PlannerOverrides, PlanRequest, Target, UnitGrid)
from gait_planner.planning_targets import is_robot_id, known_robots, known_systems
from gait_planner.planning_trajectory import MAX_AMPLITUDE_SCALE, MAX_KNOTS

__all__ = [
    'MAX_AMPLITUDE_SCALE',
    'MAX_KNOTS',
    'MESSAGE_LIMIT',
    'VELOCITY_TOL',
    'BoundedCache',
    'GaitChoice',
    'GaitListing',
    'GaitSummary',
    'MeasuredMotion',
    'Plan',
    'PlanError',
    'PlanRequest',
    'Planner',
    'PlannerCaches',
    'PlannerOverrides',
    'Target',
    'UnitGrid',
    'body_velocity_from_twist',
    'elide',
    'is_robot_id',
    'known_robots',
    'known_systems',
]
