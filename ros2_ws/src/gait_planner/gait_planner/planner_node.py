"""
The planner node ``gait_planner``: a thin ROS adapter around :mod:`gait_planner.planning`.

Services ``~/list_gaits`` (gait_interfaces/ListGaits) and ``~/plan_gait``
(gait_interfaces/PlanGait); action ``~/execute_gait`` (gait_interfaces/ExecuteGait, see
:mod:`gait_planner.planner_node_action`); publishes ``~/joint_trajectory``
(trajectory_msgs/JointTrajectory, reliable + transient local: the record of an executed plan,
which the executor takes as a goal of its ``~/follow_trajectory``) and ``~/predicted_path``
(nav_msgs/Path); subscribes ``/joint_states`` (the approach starts from the measured joints).
No physics lives here: every answer comes from the pure planning module, and every failure
answers ``success=False`` with a message while the node keeps serving: no callback lets an
exception out (it would end the spin, and the node). A request names robots by id (paths only
inside the directories of the parameter ``allowed_robot_dirs``); an ExecuteGait goal runs on
the node's own robot only, while PlanGait and ListGaits also answer for other robots (offline
planning).
"""

from __future__ import annotations

from collections.abc import Callable
import threading
import time
from typing import Any, TypeVar

from gait_interfaces.action import ExecuteGait
from gait_interfaces.msg import GaitPrediction
from gait_interfaces.srv import ListGaits, PlanGait
from gait_planner import planning
from gait_planner.planner_node_msgs import (
    gait_info_msg, path_msg, prediction_msg, request_from_msg, trajectory_msg)
from gait_common.ros import SERVICE_QOS, spin_node, survive
from nav_msgs.msg import Path
from rcl_interfaces.msg import IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import FloatingPointRange
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

__all__ = ['PlannerNode', 'main']

T = TypeVar('T')

#: QoS of ~/joint_trajectory and ~/predicted_path: a late-joining recorder still gets the plan
#: (the executor does not read them: it follows a goal of its ~/follow_trajectory).
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


class PlannerNode(Node):
    """ROS adapter of the gait planner (node name ``gait_planner``)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('gait_planner', **kwargs)
        self._declare_parameters()
        self._planner = planning.Planner(self.settings())  # its caches serve every request
        self._lock = threading.Lock()
        self._joint_state: dict[str, float] = {}
        self._joint_stamp = 0.0
        self._action: Any = None  # the ExecuteGait server, made below
        self._service_group = MutuallyExclusiveCallbackGroup()
        self._reentrant_group = ReentrantCallbackGroup()
        self.trajectory_pub = self.create_publisher(JointTrajectory, '~/joint_trajectory',
                                                    LATCHED_QOS)
        self.path_pub = self.create_publisher(Path, '~/predicted_path', LATCHED_QOS)
        self.prediction_pub = self.create_publisher(GaitPrediction, '~/prediction', LATCHED_QOS)
        self.create_subscription(JointState, '/joint_states',
                                 survive(self, '/joint_states', self.joint_state_callback), 10,
                                 callback_group=self._reentrant_group)
        self.create_service(ListGaits, '~/list_gaits', self.list_gaits_callback,
                            qos_profile=SERVICE_QOS, callback_group=self._service_group)
        self.create_service(PlanGait, '~/plan_gait', self.plan_gait_callback,
                            qos_profile=SERVICE_QOS, callback_group=self._service_group)
        try:
            from gait_planner.planner_node_action import ExecuteGaitServer
        except ImportError as exc:  # the action module is optional for the services
            self.get_logger().warning(f'~/execute_gait not available: {exc}')
        else:
            self._action = ExecuteGaitServer(self, callback_group=self._reentrant_group,
                                             goal_request=self.execution_request)
        robot = self.settings().robot
        if robot:
            threading.Thread(target=self._warm_up, args=(robot,), daemon=True,
                             name='planner-warm-up').start()
        self.get_logger().info(f'gait planner ready (robot {robot or "none"!r})')

    def _warm_up(self, robot: str) -> None:
        """Compile the robot's model and simulate its library gaits (in the background)."""
        try:
            self.planner().warm_up()
        except Exception as exc:  # a bad robot file is reported again on every request
            self.get_logger().warning(f'robot {robot!r} not ready: {exc}')

    # --- parameters ---------------------------------------------------------------------
    def _declare_parameters(self) -> None:
        self.declare_parameter('robot', '', ParameterDescriptor(
            description='Default robot configuration id (gait_bringup/config/robots/<robot>'
                        '.yaml) for requests that name neither a robot nor a system.',
            read_only=True))
        self.declare_parameter('default_period', 0.0, ParameterDescriptor(
            description='Seconds per cycle when a request gives period 0; 0 = the robot '
                        "file's planner.default_period.",
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=3600.0)]))
        self.declare_parameter('knot_spacing', 0.0, ParameterDescriptor(
            description='Seconds between trajectory knots; 0 = the robot file\'s value.',
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1.0)]))
        self.declare_parameter('max_cycles', 0, ParameterDescriptor(
            description='Largest number of cycles one request may ask for; 0 = the robot '
                        "file's planner.max_cycles.",
            integer_range=[IntegerRange(from_value=0, to_value=100000, step=1)]))
        allowed = ParameterDescriptor(
            description='Directories whose robot files (*.yaml) a request may name by absolute '
                        'path; unset or empty = none: requests name robots by id only (the '
                        'parameter robot may be a path in any case).',
            read_only=True)
        self.declare_parameter('allowed_robot_dirs', Parameter.Type.STRING_ARRAY, allowed)

    def settings(self) -> planning.PlannerOverrides:
        """Return the node's parameters as a typed record."""
        return planning.PlannerOverrides(
            robot=str(self.get_parameter('robot').value),
            default_period=float(self.get_parameter('default_period').value),
            knot_spacing=float(self.get_parameter('knot_spacing').value),
            max_cycles=int(self.get_parameter('max_cycles').value),
            allowed_robot_dirs=tuple(
                self.get_parameter_or('allowed_robot_dirs', None).value or ()))

    def planner(self) -> planning.Planner:
        """Return the planner with the node's current parameters (and the shared caches)."""
        return self._planner.with_overrides(self.settings())

    def execution_request(self, goal: ExecuteGait.Goal) -> planning.PlanRequest:
        """
        Return the PlanRequest of an ExecuteGait goal, for the robot this node drives.

        :raises planning.PlanError: When the goal names another robot or system.
        """
        return self.planner().for_running_robot(request_from_msg(goal.request))

    # --- callbacks ----------------------------------------------------------------------
    def joint_state_callback(self, msg: JointState) -> None:
        """Remember the latest measured joint positions (start of the approach) and speeds."""
        with self._lock:
            for name, pos in zip(msg.name, msg.position, strict=False):
                self._joint_state[name] = float(pos)
            self._joint_stamp = self.get_clock().now().nanoseconds * 1e-9
        if self._action is not None:  # the joint velocities a plan starts from
            self._action.motion.joints(msg)

    def current_joints(self) -> dict[str, float]:
        """Return a copy of the latest measured joint positions by name."""
        with self._lock:
            return dict(self._joint_state)

    def forget_joints(self) -> None:
        """Drop the known joint positions (the serial link is lost: they are stale)."""
        with self._lock:
            self._joint_state.clear()

    def joint_state_stamp(self) -> float:
        """Return when (node clock, s) the latest /joint_states arrived (0 before the first)."""
        with self._lock:
            return self._joint_stamp

    def list_gaits_callback(self, request: ListGaits.Request,
                            response: ListGaits.Response) -> ListGaits.Response:
        """Answer ~/list_gaits: systems, robots and the gaits of a robot's or system's model."""
        def compute() -> planning.GaitListing:
            response.systems = list(planning.known_systems())
            response.robots = list(planning.known_robots())
            listing = self.planner().list_gaits(request.robot, request.system)
            response.gaits = [gait_info_msg(g) for g in listing.gaits]
            return listing

        listing = self._answer(response, 'list_gaits', compute)
        if listing is None:
            return response
        response.success = True
        response.message = listing.message
        return response

    def _answer(self, response: Any, what: str, compute: Callable[[], T]) -> T | None:
        """
        Return ``compute()``, or None with ``response`` set to the failure.

        A PlanError is the request's fault (its message goes back, capped); anything else is
        logged and reported as an internal error, and the node keeps serving.
        """
        try:
            return compute()
        except planning.PlanError as exc:
            response.success = False
            response.message = planning.elide(exc, planning.MESSAGE_LIMIT, quote=False)
        except Exception as exc:
            text = planning.elide(repr(exc), planning.MESSAGE_LIMIT, quote=False)
            self.get_logger().error(f'{what} failed: {text}')
            response.success = False
            response.message = f'internal error in {what}: {text}'
        return None

    def make_plan_wait_joints(self, timeout: float) -> bool:
        """Wait up to ``timeout`` seconds for a first /joint_states; return True if known."""
        deadline = time.monotonic() + timeout
        while not self.current_joints() and time.monotonic() < deadline:
            time.sleep(0.02)
        return bool(self.current_joints())

    def make_plan(self, request: planning.PlanRequest) -> planning.Plan:
        """
        Plan a request from the current joint state and motion (service and action alike).

        The measured body twist and joint velocities (``ExecuteGaitServer.motion``) give the
        initial momentum: a body still gliding from the previous gait is predicted with it.

        :raises planning.PlanError: When the request is invalid or cannot be planned.
        """
        motion = self._action.motion.measured() if self._action is not None else None
        return self.planner().plan(request, current_joints=self.current_joints(),
                                   motion=motion)

    def plan_gait_callback(self, request: PlanGait.Request,
                           response: PlanGait.Response) -> PlanGait.Response:
        """Answer ~/plan_gait: validate, plan and predict; success=False with a message else."""
        def compute() -> planning.Plan:
            plan = self.make_plan(request_from_msg(request.request))
            stamp = self.get_clock().now().to_msg()
            response.trajectory = trajectory_msg(plan)
            response.predicted_path = path_msg(plan, stamp)
            response.prediction = prediction_msg(plan)
            return plan

        plan = self._answer(response, 'plan_gait', compute)
        if plan is None:
            return response
        response.success = True
        response.message = plan.message
        survive(self, 'plan_gait: publishing the prediction', self._publish_prediction)(
            response)
        return response

    def _publish_prediction(self, response: PlanGait.Response) -> None:
        self.path_pub.publish(response.predicted_path)
        self.prediction_pub.publish(response.prediction)

    def publish_plan(self, plan: planning.Plan, traj: JointTrajectory) -> None:
        """Publish ``traj`` on ~/joint_trajectory, and the ~/predicted_path and ~/prediction."""
        self.trajectory_pub.publish(traj)
        self.path_pub.publish(path_msg(plan, self.get_clock().now().to_msg()))
        self.prediction_pub.publish(prediction_msg(plan))


def main(args: list[str] | None = None) -> None:
    """Run the planner node until Ctrl-C or SIGTERM."""
    spin_node(PlannerNode, args, num_threads=4)


if __name__ == '__main__':
    main()
