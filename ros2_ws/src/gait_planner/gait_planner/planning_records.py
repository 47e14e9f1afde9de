"""
The records of gait planning, in the order a request flows through the planner.

:class:`PlanRequest` (a gait_interfaces/GaitRequest) -> :class:`Target` (the resolved robot
or system) -> :class:`GaitChoice` (the gait and how it was chosen) -> :class:`UnitGrid` (its
path on the check grid) -> :class:`Plan` (knots and prediction); or a :class:`PlanError`.
Frozen records without behaviour; :class:`gait_planner.planner.Planner` makes them. Import
them from :mod:`gait_planner.planning`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from gait_common.text import ECHO_LIMIT, elide
from gait_mechanics.gaits import Gait
from gait_mechanics.simulate import SimulationResult
import numpy as np

from gait_planner.planning_approach import JointSpec

__all__ = [
    'ECHO_LIMIT',
    'MESSAGE_LIMIT',
    'GaitCacheKey',
    'GaitChoice',
    'GaitListing',
    'GaitSummary',
    'MeasuredMotion',
    'Plan',
    'PlanError',
    'PlanRequest',
    'PlannerOverrides',
    'Target',
    'UnitGrid',
    'elide',
]

#: Characters of a whole message the planner answers with (longer ones are elided).
MESSAGE_LIMIT = 2000


class PlanError(ValueError):
    """A plan request is invalid or cannot be planned (the message says why)."""


@dataclass(frozen=True)
class PlanRequest:
    """The fields of a gait_interfaces/GaitRequest (PlanGait's request, ExecuteGait's goal)."""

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
    """
    Node parameters; zero values mean 'use the robot file's planner settings'.

    ``robot`` (set by the operator) may be an id or a file path; a request's own robot field
    may name a file only inside one of ``allowed_robot_dirs``.
    """

    robot: str = ''
    default_period: float = 0.0
    knot_spacing: float = 0.0
    max_cycles: int = 0
    allowed_robot_dirs: tuple[str, ...] = ()


@dataclass(frozen=True)
class MeasuredMotion:
    """
    Velocities measured when a plan is made: where the initial momentum comes from.

    ``twist`` is the body twist ``(vx, vy, vz, wx, wy, wz)`` in the body frame, as
    nav_msgs/Odometry carries it (its child frame is the description's body frame), or None
    when there is none; ``missing`` then says why. A joint absent from ``joint_velocities``
    counts as at rest.
    """

    twist: tuple[float, ...] | None = None
    joint_velocities: Mapping[str, float] = field(default_factory=dict)
    missing: str = 'no odometry twist'


@dataclass(frozen=True)
class Target:
    """
    What a request plans for: the system, its model inputs, joints and planner settings.

    ``robot`` is '' for a bare system, whose ``joints`` are then None (the base variables).
    """

    robot: str
    system: str
    params: tuple[tuple[str, float], ...]
    parameter_set: str | None
    joints: JointSpec | None
    default_period: float
    knot_spacing: float
    max_cycles: int


#: What identifies a gait in the planner's caches (with the model's system and parameters):
#: (library name, reversed, amplitude scale) or ('expressions', expressions, scale).
GaitCacheKey = tuple[str, bool | tuple[str, ...], float]


@dataclass(frozen=True)
class GaitChoice:
    """
    The gait a request asks for, at period 2*pi and the request's amplitude.

    :param gait: the gait (cycle phase = time at period 2*pi).
    :param label: how it was chosen, for the plan's message ("planned 'phi1'", or the direction
        goal's choice with its alignment).
    :param key: its cache key (:data:`GaitCacheKey`).
    :param cycle: its one-cycle simulation from rest, when the choice needed it (a direction
        goal compares the candidates' net motion); None until the planner simulates it.
    """

    gait: Gait
    label: str
    key: GaitCacheKey
    cycle: SimulationResult | None = None


@dataclass(frozen=True)
class UnitGrid:
    """A gait at period 2*pi on the planner's check grid: phases s (the times at period 2*pi)."""

    s: np.ndarray
    r: np.ndarray
    r_dot: np.ndarray
    r_ddot: np.ndarray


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
    """The answer of :meth:`gait_planner.planner.Planner.list_gaits`."""

    gaits: tuple[GaitSummary, ...]
    message: str = ''


@dataclass(frozen=True)
class Plan:
    """
    A planned joint trajectory and the core's prediction of the motion it causes.

    Knot arrays have shape (N,) for ``times`` (seconds from the trajectory start) and (N, J)
    for ``positions``, ``velocities`` and ``accelerations`` (joint units, joint order of
    ``joint_names``). ``path_times`` (P,) and ``path_poses`` (P, l) are the predicted fiber
    pose over the whole trajectory, approach included, starting at the identity, with the
    initial scaled momentum ``initial_momentum`` (empty for a system without momentum).
    """

    robot: str
    system: str
    gait: str
    message: str
    joint_names: tuple[str, ...]
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    approach_duration: float
    period: float
    cycles: int
    fiber_coordinates: tuple[str, ...]
    group: str
    path_times: np.ndarray
    path_poses: np.ndarray
    net_displacement_per_cycle: tuple[float, ...]
    net_displacement: tuple[float, ...]
    i_geo: tuple[float, ...]
    i_dyn: tuple[float, ...]
    gait_type: str
    min_singular_distance: float
    cycle_poses: np.ndarray | None = None
    #: Seconds from the end of the last cycle to rest (the departure segment).
    departure_duration: float = 0.0
    #: Predicted displacement of each cycle, g_k^-1 g_(k+1) (cycles, l).
    cycle_displacements: np.ndarray | None = None
    #: Scaled momentum rho the prediction starts from (eq. 5.9; from the measured motion).
    initial_momentum: tuple[float, ...] = ()
    #: Predicted body velocity xi at the end: nonzero when the body keeps gliding.
    final_body_velocity: tuple[float, ...] = ()

    @property
    def duration(self) -> float:
        """Return the duration of the whole trajectory in seconds."""
        return float(self.times[-1])
