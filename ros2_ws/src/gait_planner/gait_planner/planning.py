"""
Gait planning for a robot or a bare system: the pure logic behind the planner node.

No ROS here (the node in :mod:`gait_planner.planner_node` is a thin adapter): a
:class:`PlanRequest` (the fields of gait_interfaces/PlanGait) plus the current joint state
give a :class:`Plan` (joint trajectory knots with positions, velocities and accelerations,
the approach from the current joints, and the core's prediction of the body motion), or a
:class:`PlanError` whose message says what is wrong and how to fix it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import importlib
from typing import Any

__all__ = [
    'GaitListing',
    'GaitSummary',
    'Plan',
    'PlanError',
    'PlanRequest',
    'PlannerOverrides',
    'known_robots',
    'known_systems',
    'list_gaits',
    'plan_gait',
    'warm_up',
]


class PlanError(ValueError):
    """A plan request is invalid or cannot be planned (the message says why)."""


@dataclass(frozen=True)
class PlanRequest:
    """The fields of a gait_interfaces/PlanGait request (and of an ExecuteGait goal)."""

    robot: str = ''
    system: str = ''
    gait: str = ''
    expressions: tuple[str, ...] = ()
    period: float = 0.0
    cycles: int = 1
    amplitude_scale: float = 0.0
    direction_goal: str = ''


@dataclass(frozen=True)
class PlannerOverrides:
    """Node parameters; zero values mean 'use the robot file's planner settings'."""

    robot: str = ''
    default_period: float = 0.0
    knot_spacing: float = 0.0
    max_cycles: int = 0


@dataclass(frozen=True)
class GaitSummary:
    """One library gait as gait_interfaces/GaitInfo describes it."""

    name: str
    system: str
    description: str = ''
    source: str = ''
    claim: str = ''
    gait_type: str = ''
    reconstruction: bool = False
    expressions: tuple[str, ...] = ()


@dataclass(frozen=True)
class GaitListing:
    """The answer of :func:`list_gaits`."""

    gaits: tuple[GaitSummary, ...]
    message: str = ''


@dataclass(frozen=True)
class Plan:
    """
    A planned joint trajectory and the core's prediction of the motion it causes.

    Knot arrays have shape (N,) for ``times`` (seconds from the trajectory start) and (N, J)
    for ``positions``, ``velocities`` and ``accelerations`` (joint units, joint order of
    ``joint_names``). ``path_times`` (P,) and ``path_poses`` (P, l) are the predicted fiber
    pose over the whole trajectory, approach included, starting at the identity.
    """

    robot: str
    system: str
    gait: str
    message: str
    joint_names: tuple[str, ...]
    times: Any
    positions: Any
    velocities: Any
    accelerations: Any
    approach_duration: float
    period: float
    cycles: int
    fiber_coordinates: tuple[str, ...]
    group: str
    path_times: Any
    path_poses: Any
    net_displacement_per_cycle: tuple[float, ...]
    net_displacement: tuple[float, ...]
    i_geo: tuple[float, ...]
    i_dyn: tuple[float, ...]
    gait_type: str
    min_singular_distance: float
    cycle_poses: Any = field(default=None)

    @property
    def duration(self) -> float:
        """Return the duration of the whole trajectory in seconds."""
        return float(self.times[-1])


def _core_module(name: str) -> Any:
    """Import a mechanics-core module, or raise PlanError saying the core is not available."""
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise PlanError(f'mechanics core not available: {exc}') from exc


def known_systems() -> tuple[str, ...]:
    """Return the mechanics-core system ids."""
    try:
        from gait_planner.catalog import SYSTEM_IDS
    except ImportError:
        from gait_bringup.robot_config import KNOWN_SYSTEMS as SYSTEM_IDS
    return tuple(SYSTEM_IDS)


def known_robots() -> tuple[str, ...]:
    """Return the robot configuration ids."""
    try:
        from gait_bringup.robot_config import list_robots
    except ImportError:
        return ()
    return tuple(list_robots())


def warm_up(robot: str) -> None:
    """
    Load a robot's configuration and compile its model now, so the first request is fast.

    :raises PlanError: When the robot or its model cannot be loaded.
    """
    raise PlanError('mechanics core not available: planning is not implemented yet')


def list_gaits(robot: str, system: str, *, default_robot: str = '') -> GaitListing:
    """
    Return the library gaits of a robot's or a system's model.

    Both empty: no gaits (the ListGaits convention: systems and robots only).

    :raises PlanError: On an unknown robot or system, or when the library is not available.
    """
    if not robot and not system:
        return GaitListing((), 'give a robot or a system to list its gaits')
    _core_module('gait_planner.gaits.library')
    raise PlanError('gait library not available yet')


def plan_gait(request: PlanRequest, *, current_joints: dict[str, float] | None = None,
              overrides: PlannerOverrides | None = None) -> Plan:
    """
    Plan a request (see the module docstring).

    :raises PlanError: When the request is invalid or cannot be planned.
    """
    if request.robot:
        from gait_bringup.robot_config import load_robot, RobotConfigError
        try:
            load_robot(request.robot)
        except RobotConfigError as exc:
            raise PlanError(str(exc)) from exc
    elif request.system and request.system not in known_systems():
        raise PlanError(f'system: unknown system {request.system!r}; known systems: '
                        f'{", ".join(known_systems())}.')
    _core_module('gait_planner.model')
    raise PlanError('mechanics core not available: planning is not implemented yet')
