"""
The planner's ExecuteGait action server (``~/execute_gait``), used by the planner node.

A goal is planned like a PlanGait request, sent with a start stamp slightly in the future as a
goal of the executor's action ``~/follow_trajectory`` (gait_interfaces/FollowTrajectory; the
trajectory is also published on ``~/joint_trajectory`` as the record of the plan, which the
executor does not read), then followed through that goal's feedback and result. Feedback
(about 5 Hz and at every cycle boundary) carries the cycle, the progress and the predicted and
measured fiber pose (measured from ``/odom`` relative to the pose at the start, when odometry
arrives). Cancel cancels the follow goal: the robot holds where it is. One goal runs at a
time and the newest wins, as with joint_trajectory_controller: a new goal preempts the running
one, which cancels its follow goal (the robot holds, as on cancel) and ends aborted,
"preempted"; the new goal is then planned from the held joints and sent as a new follow goal.
Every plan starts from the measured motion (:class:`LatestMotion`: the latest /odom twist and
/joint_states velocities), so a body still gliding from the previous gait is predicted with
its momentum.

A goal runs on the planner's own robot: one naming another robot or a system other than the
robot's is refused at acceptance, gets no serial number and so preempts nothing. No callback
lets an exception out.

"Newest" means accepted last: goal requests are handled one at a time, in the order the server
takes them from the middleware (the action server has its own mutually exclusive callback
group), and each goal is numbered at acceptance. A client's goals arrive in the order it sent
them, so the last one it sends wins; among several clients, the goal with the latest acceptance
stamp (``stamp`` of the goal response) wins. A goal superseded before it moved the robot ends
"preempted by a newer goal before it started".

A goal follows the executor's own progress: feedback carries the follow goal's ``progress``,
and a pause (the follow feedback's ``paused``) extends the goal's deadline by the time spent
paused. A goal that ends while its follow goal still runs (an abort, an internal error) first
cancels it, so that a later resume cannot move the robot with no goal following it. An action
client's result never comes from a server that died, so liveness is watched apart: a goal
whose executor stops publishing ``~/state`` or the follow feedback (a restarted executor knows
nothing of the goal), or whose ``/joint_states`` go silent, for ``liveness_timeout`` seconds
aborts, naming the node that is gone (the executor is told to hold). Until a goal follows the
executor (while it waits, plans or stops), the server sends a heartbeat feedback every
``HEARTBEAT_PERIOD`` s (the last feedback again, or an empty one with no fiber coordinates
before the first), so that a client can tell a dead planner by feedback silence.
"""

from __future__ import annotations

import bisect
from collections.abc import Callable
import math
import threading
import time
from typing import Any

from action_msgs.msg import GoalStatus
from gait_interfaces.action import ExecuteGait, FollowTrajectory
from gait_interfaces.msg import ExecutorState
from gait_planner import planning
from gait_mechanics.lie import group_by_name
from gait_mechanics.poses import from_pose_fields
from gait_planner.planner_node_link import LinkWatch
from gait_planner.planner_node_msgs import request_from_msg, trajectory_msg, twist_values
from gait_common.ros import SERVICE_QOS, survive
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.action import ActionClient, ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

__all__ = ['ExecuteGaitServer', 'LatestMotion', 'OdomHistory']

#: Seconds between sending the follow goal and its start stamp (the executor gets it first).
START_LEAD = 0.2
#: Seconds to wait for a first /joint_states message before refusing a goal.
JOINT_STATE_TIMEOUT = 10.0
#: Seconds to wait for the executor to accept the follow goal.
ACCEPT_TIMEOUT = 5.0
#: Seconds after which an unanswered follow goal request is sent again (rclpy's ActionClient
#: can drop a response that races its own bookkeeping, ros2/rclpy#1123; a goal accepted
#: meanwhile is replaced in the executor by the resent one, the newest).
RESEND_AFTER = 1.0
#: Seconds to wait for the executor's answer to a cancel (then ~/stop holds the robot).
CANCEL_TIMEOUT = 3.0
#: Seconds a new goal waits for the goal it preempts to stop the executor and end.
PREEMPT_TIMEOUT = 10.0
#: An /odom twist received longer ago than this (s) is not taken as the current motion.
TWIST_MAX_AGE = 2.0


class LatestMotion:
    """The latest /odom twist and /joint_states velocities: the motion a plan starts from."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._twist: tuple[float, ...] | None = None
        self._received = -math.inf
        self._velocities: dict[str, float] = {}

    def odom(self, msg: Odometry) -> None:
        """Take the twist of an odometry message (body frame, its child frame)."""
        twist = twist_values(msg)
        with self._lock:
            self._twist, self._received = twist, time.monotonic()

    def joints(self, msg: JointState) -> None:
        """Take the joint velocities of a joint state (none given: at rest)."""
        with self._lock:
            for i, name in enumerate(msg.name):
                self._velocities[name] = float(msg.velocity[i]) if i < len(msg.velocity) \
                    else 0.0

    def measured(self) -> planning.MeasuredMotion:
        """Return the current motion, or why there is no twist to plan from."""
        with self._lock:
            age = time.monotonic() - self._received
            if self._twist is None:
                return planning.MeasuredMotion(missing='no /odom twist received')
            if age > TWIST_MAX_AGE:
                return planning.MeasuredMotion(missing=f'the last /odom is {age:.1f} s old')
            return planning.MeasuredMotion(twist=self._twist,
                                           joint_velocities=dict(self._velocities))


#: Default of ``liveness_timeout``: seconds without the executor's ~/state or /joint_states
#: after which a goal aborts (the node is gone or stalled).
LIVENESS_TIMEOUT = 3.0
#: Longest gap (s) between two feedbacks of an active goal (a heartbeat fills the gaps).
HEARTBEAT_PERIOD = 0.5


def _seconds(stamp: Any) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


class OdomHistory:
    """
    Stamped fiber poses from /odom, angles unwrapped, interpolated at any stamp.

    The poses are those of :attr:`group`; setting another group starts the history afresh (a
    goal for a fiber of another dimension must not meet the poses of the last one). A message
    whose pose is not finite or whose stamp goes back is dropped.
    """

    def __init__(self, maxlen: int = 20000) -> None:
        self._lock = threading.Lock()
        self._t: list[float] = []
        self._g: list[np.ndarray] = []
        self._maxlen = maxlen
        self._group: Any = None

    @property
    def group(self) -> Any:
        """Return the fiber group of the poses (None: odometry is not recorded)."""
        return self._group

    @group.setter
    def group(self, group: Any) -> None:
        with self._lock:
            if group is not self._group:
                self._t.clear()
                self._g.clear()
            self._group = group

    def add(self, stamp: float, msg: Odometry) -> None:
        """Append one odometry message (needs :attr:`group` set)."""
        group = self.group
        if group is None or not math.isfinite(stamp):
            return
        p, o = msg.pose.pose.position, msg.pose.pose.orientation
        x, y, z, w = o.x, o.y, o.z, o.w
        if not all(math.isfinite(v) for v in (p.x, p.y, x, y, z, w)):
            return
        coords = from_pose_fields(group, p.x, p.y, (x, y, z, w))
        with self._lock:
            if group is not self._group:  # the group changed meanwhile: not its pose
                return
            if self._g:
                prev = self._g[-1]
                for i in group.angle_indices:
                    coords[i] += 2 * math.pi * round((prev[i] - coords[i]) / (2 * math.pi))
            if self._t and stamp <= self._t[-1]:
                return
            self._t.append(stamp)
            self._g.append(coords)
            if len(self._t) > self._maxlen:
                del self._t[:1000]
                del self._g[:1000]

    def latest_stamp(self) -> float:
        """Return the newest stamp (-inf when empty)."""
        with self._lock:
            return self._t[-1] if self._t else -math.inf

    def at(self, stamp: float) -> np.ndarray | None:
        """Return the pose at ``stamp`` (linear interpolation), or None when not covered."""
        with self._lock:
            if not self._t or stamp < self._t[0] or stamp > self._t[-1]:
                return None
            k = bisect.bisect_left(self._t, stamp)
            if self._t[k] == stamp or k == 0:
                return self._g[k].copy()
            t0, t1 = self._t[k - 1], self._t[k]
            w = (stamp - t0) / (t1 - t0)
            return (1 - w) * self._g[k - 1] + w * self._g[k]


class _Follow:
    """A FollowTrajectory goal of the executor: its handle, result and latest feedback."""

    def __init__(self) -> None:
        self.handle: Any = None
        self.result: Any = None  # the future of the result
        self.feedback: FollowTrajectory.Feedback | None = None
        self.heard = time.monotonic()  # when the executor last said something of the goal

    def on_feedback(self, msg: Any) -> None:
        """Take a feedback message (the client's callback)."""
        self.feedback = msg.feedback
        self.heard = time.monotonic()

    def outcome(self) -> tuple[int, Any] | None:
        """Return (status, FollowTrajectory.Result) once the goal ended, else None."""
        if self.result is None or not self.result.done() or self.result.result() is None:
            return None
        answer = self.result.result()
        return int(answer.status), answer.result


class ExecuteGaitServer:
    """ExecuteGait for a :class:`gait_planner.planner_node.PlannerNode`."""

    def __init__(self, node: Any, *, callback_group: Any,
                 goal_request: Callable[[Any], planning.PlanRequest] | None = None) -> None:
        """
        Serve ``~/execute_gait`` on ``node``.

        :param goal_request: turns a goal into the request to plan, raising PlanError for a
            goal the node refuses (another robot's); None plans every goal as it is.
        """
        self.node = node
        self._goal_request = goal_request
        node.declare_parameter('executor', '/gait_executor', ParameterDescriptor(
            description='Name of the executor node (its ~/follow_trajectory, ~/state and '
                        '~/stop).', read_only=True))
        node.declare_parameter('liveness_timeout', LIVENESS_TIMEOUT, ParameterDescriptor(
            description='Seconds without the executor ~/state or /joint_states after which a '
                        'goal aborts, naming the node that is gone.', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.5, to_value=600.0)]))
        executor = str(node.get_parameter('executor').value)
        self.executor_name = executor
        self.liveness_timeout = float(node.get_parameter('liveness_timeout').value)
        self._busy = threading.Lock()
        self._count = 0
        self._newest = 0  # serial number of the newest goal: an older running one yields
        self._newest_lock = threading.Lock()
        self._serials: dict[bytes, int] = {}  # accepted goals not yet executing: their serial
        self._refused: dict[bytes, str] = {}  # accepted goals for another robot: the reason
        self._active: dict[bytes, list[Any]] = {}  # [handle, last feedback time, feedback]
        self._active_lock = threading.Lock()
        self._follow: _Follow | None = None  # the follow goal of the running goal
        self._state: ExecutorState | None = None
        self._state_time = -math.inf  # time.monotonic() of the latest ~/state
        self._state_lock = threading.Lock()
        self.odom = OdomHistory()
        # A lost serial link refuses and aborts goals; the joints known before are forgotten.
        self.link_watch = LinkWatch(node, callback_group=callback_group,
                                    on_lost=getattr(node, 'forget_joints', None))
        # The latest twist (fed by the /odom callback below) and joint velocities (fed by the
        # planner node's own /joint_states callback): the motion a plan starts from.
        self.motion = LatestMotion()
        node.create_subscription(ExecutorState, f'{executor}/state',
                                 survive(node, f'{executor}/state', self._state_callback), 10,
                                 callback_group=callback_group)
        node.create_subscription(Odometry, '/odom', survive(node, '/odom', self._odom_callback),
                                 50, callback_group=callback_group)
        self.stop_client = node.create_client(Trigger, f'{executor}/stop',
                                              callback_group=callback_group)
        self.follow_client = ActionClient(
            node, FollowTrajectory, f'{executor}/follow_trajectory',
            goal_service_qos_profile=SERVICE_QOS, result_service_qos_profile=SERVICE_QOS,
            cancel_service_qos_profile=SERVICE_QOS, callback_group=callback_group)
        # Its own mutually exclusive group: rclpy handles goal requests of a reentrant group
        # concurrently, so they would race for "newest"; here they are accepted one at a time,
        # in arrival order (the goals themselves still execute concurrently, as tasks).
        self.server = ActionServer(
            node, ExecuteGait, '~/execute_gait', execute_callback=self.execute_callback,
            goal_callback=self.goal_callback, cancel_callback=lambda _: CancelResponse.ACCEPT,
            handle_accepted_callback=self.handle_accepted_callback,
            goal_service_qos_profile=SERVICE_QOS, result_service_qos_profile=SERVICE_QOS,
            cancel_service_qos_profile=SERVICE_QOS,
            callback_group=MutuallyExclusiveCallbackGroup())
        node.create_timer(HEARTBEAT_PERIOD / 2, self._heartbeat, callback_group=callback_group)

    # --- inputs -------------------------------------------------------------------------
    def _state_callback(self, msg: ExecutorState) -> None:
        with self._state_lock:
            self._state = msg
            self._state_time = time.monotonic()

    def _odom_callback(self, msg: Odometry) -> None:
        # One /odom subscription feeds the pose history and the latest twist.
        self.motion.odom(msg)
        self.odom.add(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, msg)

    def state(self) -> ExecutorState | None:
        """Return the latest executor state."""
        with self._state_lock:
            return self._state

    def _now(self) -> float:
        return self.node.get_clock().now().nanoseconds * 1e-9

    def _joint_state_source(self) -> str:
        """Name the publishers of /joint_states (the bridge), for a message."""
        names = sorted({f'{i.node_namespace.rstrip("/")}/{i.node_name}'
                        for i in self.node.get_publishers_info_by_topic('/joint_states')})
        return ', '.join(names) or '(no publisher)'

    def _lost_node(self, bridge: str, follow: _Follow | None = None) -> str:
        """Return why a node a goal needs is gone (its output went silent), or ''."""
        with self._state_lock:
            silent = time.monotonic() - self._state_time
        if math.isfinite(silent) and silent > self.liveness_timeout:
            return (f'the executor {self.executor_name} is gone or stalled: no '
                    f'{self.executor_name}/state for {silent:.1f} s')
        silent = time.monotonic() - follow.heard if follow is not None else 0.0
        if silent > self.liveness_timeout and follow is not None and follow.outcome() is None:
            return (f'the executor {self.executor_name} is gone or stalled (or restarted): no '
                    f'feedback of its follow_trajectory goal for {silent:.1f} s')
        silent = self._now() - self.node.joint_state_stamp()
        if silent > self.liveness_timeout:
            return (f'the bridge {bridge} is gone or stalled: no /joint_states for '
                    f'{silent:.1f} s')
        return ''

    # --- the action ---------------------------------------------------------------------
    def goal_callback(self, goal: ExecuteGait.Goal) -> GoalResponse:
        """Accept every goal (a refused one ends at once with its reason, preempting nothing)."""
        return GoalResponse.ACCEPT

    def _refusal(self, handle: Any) -> str:
        """Return why a goal cannot run on this planner's robot ('' when it can)."""
        if self._goal_request is None:
            return ''
        try:
            self._goal_request(handle.request)
        except planning.PlanError as exc:
            return str(exc)
        except Exception as exc:  # the node keeps serving: report it
            return f'internal error: {exc!r}'
        return ''

    def handle_accepted_callback(self, handle: Any) -> None:
        """
        Give an accepted goal its serial number (acceptance order), then execute it.

        A goal for another robot gets no number: it ends with its reason and preempts nothing.
        """
        key = bytes(handle.goal_id.uuid)
        refusal = self._refusal(handle)
        with self._newest_lock:
            if refusal:
                self._refused[key] = refusal
            else:
                self._newest += 1
                self._serials[key] = self._newest
        if not refusal and self._busy.locked():
            self.node.get_logger().info('execute_gait: a new goal preempts the running one')
        handle.execute()

    # --- feedback and heartbeat ---------------------------------------------------------
    def _publish_feedback(self, handle: Any, feedback: ExecuteGait.Feedback) -> None:
        # Published under the lock the heartbeat holds, so a repeat of an older feedback can
        # never go out after a newer one (the client's last feedback is the goal's last).
        with self._active_lock:
            handle.publish_feedback(feedback)
            entry = self._active.get(bytes(handle.goal_id.uuid))
            if entry is not None:
                entry[1], entry[2] = time.monotonic(), feedback

    def _heartbeat(self) -> None:
        """Repeat the last feedback of every active goal that sent none for a while."""
        now = time.monotonic()
        with self._active_lock:
            for entry in self._active.values():
                handle, last, feedback = entry
                if now - last >= HEARTBEAT_PERIOD and handle.is_active:
                    handle.publish_feedback(feedback)
                    entry[1] = now

    def _hold(self, follow: _Follow | None) -> str:
        """Cancel ``follow`` if it still runs (the robot holds); say so ('' if not)."""
        if follow is None or follow.handle is None or follow.outcome() is not None:
            return ''
        return f'; the executor holds: {self._cancel_follow(follow)}'

    def _cancel_follow(self, follow: _Follow | None) -> str:
        """
        Cancel the follow goal and return what the executor holds ('holding {...}').

        An executor that does not confirm the cancel within CANCEL_TIMEOUT (or a goal that
        ended already) is told to hold by ``~/stop``.
        """
        if follow is not None and follow.handle is not None and follow.outcome() is None:
            follow.handle.cancel_goal_async()
            deadline = time.monotonic() + CANCEL_TIMEOUT
            while follow.outcome() is None and time.monotonic() < deadline:
                time.sleep(0.01)
            outcome = follow.outcome()
            if outcome is not None and outcome[1].error_code == FollowTrajectory.Result.CANCELED:
                return outcome[1].error_string.removeprefix('canceled; ')
        return self._stop_executor()

    def _send_follow(self, handle: Any, serial: int, traj: Any) -> tuple[_Follow, str]:
        """Send ``traj`` as a follow goal; return it and '' once accepted, else the reason."""
        follow = _Follow()
        name = f'{self.executor_name}/follow_trajectory'
        if not self.follow_client.wait_for_server(timeout_sec=ACCEPT_TIMEOUT):
            return follow, (f'the executor {self.executor_name} is not available: no action '
                            f'server {name} within {ACCEPT_TIMEOUT:g} s (is it running?)')
        goal = FollowTrajectory.Goal(trajectory=traj)
        deadline = time.monotonic() + ACCEPT_TIMEOUT
        while True:
            future = self.follow_client.send_goal_async(goal,
                                                        feedback_callback=follow.on_feedback)
            resend = time.monotonic() + RESEND_AFTER
            while not future.done() and time.monotonic() < min(resend, deadline):
                time.sleep(0.005)
            if future.done():
                break
            if time.monotonic() >= deadline:
                return follow, (f'the executor {self.executor_name} did not answer the goal '
                                f'within {ACCEPT_TIMEOUT:g} s')
            if handle.is_cancel_requested or serial != self._newest:
                return follow, ''  # the caller sees why; nothing was accepted
        goal_handle = future.result()
        if goal_handle is None or not goal_handle.accepted:
            return follow, f'the executor {self.executor_name} refused the goal'
        follow.handle = goal_handle
        follow.result = goal_handle.get_result_async()
        follow.heard = time.monotonic()
        return follow, ''

    def _hold_after_loss(self) -> str:
        """Stop the executor after a lost node (it may be the one gone); say what happened."""
        answer = self._stop_executor()
        if answer.startswith('holding'):
            return f'; the executor holds: {answer}'
        return f' ({answer})'

    def _fail(self, handle: Any, message: str, plan: Any = None) -> ExecuteGait.Result:
        message = planning.elide(message, planning.MESSAGE_LIMIT, quote=False)
        try:
            handle.abort()
        except Exception as exc:  # already ended, or the node is going down: still answer
            self.node.get_logger().warning(f'execute_gait: cannot abort the goal: {exc!r}')
        self.node.get_logger().warning(f'execute_gait failed: {message}')
        return ExecuteGait.Result(success=False, message=message,
                                  fiber_coordinates=list(plan.fiber_coordinates) if plan else [])

    def _stop_executor(self) -> str:
        if not self.stop_client.wait_for_service(timeout_sec=2.0):
            return 'executor ~/stop not available'
        future = self.stop_client.call_async(Trigger.Request())
        deadline = time.monotonic() + 3.0
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.01)
        return future.result().message if future.done() and future.result() else \
            'no answer from the executor ~/stop'

    def execute_callback(self, handle: Any) -> ExecuteGait.Result:
        """Plan, publish, follow the executor and report; cancel stops and holds."""
        key = bytes(handle.goal_id.uuid)
        with self._newest_lock:
            refused = self._refused.pop(key, None)
        if refused is None and key not in self._serials:  # not through handle_accepted
            refused = self._refusal(handle) or None
        if refused is not None:
            return self._fail(handle, refused)
        with self._newest_lock:
            serial = self._serials.pop(key, None)
            if serial is None:  # executed without handle_accepted_callback: number it now
                self._newest += 1
                serial = self._newest
        with self._active_lock:
            self._active[key] = [handle, -math.inf, ExecuteGait.Feedback()]
        try:
            return self._execute_when_free(handle, serial)
        finally:
            with self._active_lock:
                del self._active[key]

    def _execute_when_free(self, handle: Any, serial: int) -> ExecuteGait.Result:
        # Wait for the running goal to yield; a newer goal arriving meanwhile supersedes this
        # one at once (the lock is not fair, so that is checked while waiting).
        deadline = time.monotonic() + PREEMPT_TIMEOUT
        while not self._busy.acquire(timeout=0.02):
            if serial != self._newest:
                return self._preempted(handle, None, 'before it started')
            if time.monotonic() > deadline:
                return self._fail(handle, f'the running goal did not yield within '
                                  f'{PREEMPT_TIMEOUT:g} s')
        try:
            self._follow = None
            if serial != self._newest:
                return self._preempted(handle, None, 'before it started')
            return self._execute(handle, serial)
        except Exception as exc:  # the node must keep serving: report it
            return self._fail(handle, f'internal error: {exc!r}{self._hold(self._follow)}')
        finally:
            self._busy.release()

    def _preempted(self, handle: Any, plan: Any, where: str,
                   follow: _Follow | None = None) -> ExecuteGait.Result:
        """Abort a goal a newer one replaces; a started one first cancels its follow goal."""
        message = f'preempted by a newer goal {where}'
        if plan is not None:
            message += f'; the executor holds: {self._cancel_follow(follow)}'
        return self._fail(handle, message, plan)

    def _execute(self, handle: Any, serial: int) -> ExecuteGait.Result:
        if lost := self.link_watch.problem():
            return self._fail(handle, f'{lost}; not starting (the bridge reconnects when the '
                              'port is back)')
        if not self.node.current_joints():
            self.node.make_plan_wait_joints(JOINT_STATE_TIMEOUT)
        if not self.node.current_joints():
            return self._fail(handle, f'no /joint_states within {JOINT_STATE_TIMEOUT:g} s: '
                              'is the bridge running? (the approach starts at the measured '
                              'joints)')
        # A node just restarted (or still being discovered) gets liveness_timeout to be heard
        # again before the goal is refused; the plan then starts from its fresh joints.
        deadline = time.monotonic() + self.liveness_timeout
        while self._lost_node(self._joint_state_source()) and time.monotonic() < deadline:
            if handle.is_cancel_requested or serial != self._newest:
                break
            time.sleep(0.05)
        try:
            goal = handle.request
            plan = self.node.make_plan(self._goal_request(goal) if self._goal_request
                                       else request_from_msg(goal.request))
        except planning.PlanError as exc:
            return self._fail(handle, str(exc))
        if serial != self._newest:  # superseded while planning: it never moves the robot
            return self._preempted(handle, None, 'before it started')
        bridge = self._joint_state_source()
        lost = self._lost_node(bridge)
        if lost:  # do not start a motion nobody could follow
            return self._fail(handle, lost, plan)
        group = group_by_name(plan.group)
        self.odom.group = group
        self._count += 1
        traj = trajectory_msg(plan)
        start = self._now() + START_LEAD
        ns = round(start * 1e9)
        traj.header.stamp.sec, traj.header.stamp.nanosec = ns // 10 ** 9, ns % 10 ** 9
        self.node.publish_plan(plan, traj)
        self.node.get_logger().info(f'execute_gait {self._count} ({plan.gait}): {plan.message}')
        # The executor takes the trajectory as a follow goal (or says why not).
        follow, refused = self._send_follow(handle, serial, traj)
        self._follow = follow
        if refused:
            return self._fail(handle, refused + self._hold_after_loss(), plan)
        # The executor's own progress drives the goal: the trajectory ends ``plan.duration``
        # after ``start`` plus the time the executor spent paused (seen in its feedback).
        end = start + plan.duration
        paused_total, paused_since = 0.0, None
        coords = list(plan.fiber_coordinates)
        last_cycle = 0
        next_feedback = 0.0
        while True:
            now = self._now()
            if handle.is_cancel_requested:
                held = self._cancel_follow(follow)
                handle.canceled()
                return ExecuteGait.Result(
                    success=False, message=f'canceled at t = {max(0.0, now - start):.3f} s; '
                    f'the executor holds: {held}', fiber_coordinates=coords,
                    predicted_net_displacement=list(plan.net_displacement),
                    measured_net_displacement=self._measured(group, start, now) or [])
            if serial != self._newest:
                return self._preempted(handle, plan, f'at t = {max(0.0, now - start):.3f} s',
                                       follow)
            if lost := self.link_watch.problem():
                return self._fail(handle, f'{lost}; the executor holds: '
                                  f'{self._cancel_follow(follow)}', plan)
            outcome = follow.outcome()
            if outcome is not None and outcome[0] == GoalStatus.STATUS_SUCCEEDED:
                break
            if outcome is not None:
                return self._fail(handle, f'the executor ended the trajectory: '
                                  f'{outcome[1].error_string}', plan)
            lost = self._lost_node(bridge, follow)
            if lost:
                return self._fail(handle, lost + self._hold_after_loss(), plan)
            fb = follow.feedback
            stamp = now
            if fb is not None:
                stamp = _seconds(fb.header.stamp)
                began = _seconds(fb.start)
                if began > start + 1e-3:  # the goal came late: the executor started it then
                    start = began
                    traj.header.stamp = fb.start
                    self.node.trajectory_pub.publish(traj)  # the record: the real start
                if fb.paused and paused_since is None:
                    paused_since = stamp
                elif not fb.paused and paused_since is not None:
                    paused_total += max(0.0, stamp - paused_since)
                    paused_since = None
            end = start + plan.duration + paused_total
            progress = min(1.0, max(0.0, fb.progress)) if fb is not None else 0.0
            elapsed = progress * plan.duration
            cycle = min(plan.cycles, max(1, math.floor(
                (elapsed - plan.approach_duration) / plan.period) + 1))
            if now >= next_feedback or cycle != last_cycle:
                self._feedback(handle, plan, group, start, stamp, elapsed, cycle, progress,
                               moving=fb is not None and not fb.paused and now >= start)
                next_feedback = now + 0.2
                last_cycle = cycle
            # A paused goal stays alive: its deadline moves on while the executor is paused.
            if paused_since is None and now > end + 10.0 + plan.duration:
                return self._fail(handle, 'the executor did not finish the trajectory'
                                  f'{self._hold(follow)}', plan)
            time.sleep(0.02)
        # Wait (briefly) for odometry covering the end of the trajectory.
        wait_until = time.monotonic() + 1.0
        while self.odom.latest_stamp() < end and time.monotonic() < wait_until:
            time.sleep(0.02)
        measured = self._measured(group, start, end)
        self._feedback(handle, plan, group, start, end, plan.duration, plan.cycles, 1.0)
        handle.succeed()
        message = plan.message
        if measured is None:
            message += ' No /odom received: measured displacement unavailable.'
        return ExecuteGait.Result(
            success=True, message=message, fiber_coordinates=coords,
            predicted_net_displacement=list(plan.net_displacement),
            measured_net_displacement=measured or [])

    def _measured(self, group: Any, start: float, stamp: float) -> list[float] | None:
        g0, g1 = self.odom.at(start), self.odom.at(min(stamp, self.odom.latest_stamp()))
        if g0 is None or g1 is None:
            return None
        rel = np.asarray(group.compose(group.inverse(g0), g1), float)
        for i in group.angle_indices:  # keep the unwrapped angle difference
            rel[i] = g1[i] - g0[i] if group.name != 'SO(3)' else rel[i]
        return [float(v) for v in rel]

    def _feedback(self, handle: Any, plan: Any, group: Any, start: float, stamp: float,
                  elapsed: float, cycle: int, progress: float, moving: bool = False) -> None:
        """
        Publish the progress and the predicted and measured poses.

        ``elapsed`` (s) is the trajectory time the executor reached at ``stamp``; while the
        joints move (``moving``), the predicted pose is taken at the newest odometry stamp
        (odometry trails the clock by a few ms).
        """
        latest = self.odom.latest_stamp()
        measured = self._measured(group, start, stamp) if latest >= start else None
        if measured is not None and moving:
            elapsed -= max(0.0, stamp - latest)
        elapsed = min(max(0.0, elapsed), plan.duration)
        predicted = [float(np.interp(elapsed, plan.path_times, plan.path_poses[:, i]))
                     for i in range(plan.path_poses.shape[1])]
        self._publish_feedback(handle, ExecuteGait.Feedback(
            cycle=int(cycle), progress=float(progress),
            fiber_coordinates=list(plan.fiber_coordinates), predicted_pose=predicted,
            measured_pose=measured or [], measured_available=measured is not None))
