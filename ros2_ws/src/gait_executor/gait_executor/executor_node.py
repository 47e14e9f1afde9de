"""
The executor node ``gait_executor``: streams a joint trajectory at a fixed rate.

Takes trajectories two ways, as joint_trajectory_controller does:

- the action ``~/follow_trajectory`` (gait_interfaces/FollowTrajectory, after
  control_msgs/FollowJointTrajectory): the goal is checked at acceptance (a failing one ends
  aborted with INVALID_GOAL, INVALID_JOINTS or OLD_HEADER_TIMESTAMP and the reason, and the
  running motion goes on); the newest goal wins, replacing the running one from the current
  commanded state with no hold in between (the replaced goal ends aborted, PREEMPTED); cancel
  holds the robot; feedback at ``feedback_rate_hz`` carries the desired (sampled), actual
  (``/joint_states``) and error states; the path tolerance is checked while it runs, the goal
  tolerance after its end (within ``goal_time_tolerance``);
- the topic ``trajectory_topic`` (default ``~/joint_trajectory``, reliable + volatile, so a
  restarted executor never receives an old trajectory again; remappable by the parameter or a
  ``--ros-args -r`` remap), for streaming clients: a message replaces the running trajectory
  (and preempts a running goal), an empty one (no points) stops and holds;
  ``header.frame_id`` is ignored.

Subscribes ``/joint_states`` (the commanded state starts from the first measurement; the latest
is the goals' actual state); publishes ``/joint_commands`` (sensor_msgs/JointState with
positions and velocities) at ``rate_hz`` from a dedicated thread that sleeps to absolute
monotonic deadlines (:mod:`gait_executor.loop`), and ``~/state``
(gait_interfaces/ExecutorState, ``trajectory_id`` = the goal id in hex, or ``topic-N`` for the
N-th topic message) at ``state_rate_hz``. Services ``~/stop`` (hold position; ends a running
goal), ``~/pause`` and ``~/resume`` (std_srvs/Trigger; a goal stays active while paused).
Sampling and the trajectory checks live in the pure
:class:`gait_executor.sampler.TrajectorySampler`; a rejected trajectory is logged with its
reason and the loop goes on.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
import math
import threading
import time
from typing import Any

from gait_executor.loop import FixedRateLoop
from gait_executor.sampler import (
    check_trajectory, JointLimit, Trajectory, TrajectoryPoint, TrajectorySampler)
from gait_interfaces.action import FollowTrajectory
from gait_interfaces.msg import ExecutorState
from gait_common.robot_config import load_robot
from gait_common.ros import SERVICE_QOS, spin_node, survive
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

__all__ = ['ExecutorNode', 'error_code', 'main', 'trajectory_from_msg']

#: The trajectory topic: volatile (joint_trajectory_controller's), so that a restarted executor
#: never takes an old trajectory again; depth 1 (a newer message replaces an older one anyway).
TRAJECTORY_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.VOLATILE)
Result = FollowTrajectory.Result
MODE_NAMES = {ExecutorState.MODE_IDLE: 'idle', ExecutorState.MODE_RUNNING: 'running',
              ExecutorState.MODE_PAUSED: 'paused', ExecutorState.MODE_HOLDING: 'holding'}

#: Allowed ``rate_hz`` (Hz); ``gaitctl up --rate`` checks it before starting the node.
RATE_RANGE = (10.0, 1000.0)


def _seconds(stamp: Any) -> float:
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9


def trajectory_from_msg(msg: JointTrajectory, trajectory_id: str) -> Trajectory:
    """Return the sampler's Trajectory of a JointTrajectory (``header.frame_id`` ignored)."""
    points = tuple(
        TrajectoryPoint(_seconds(p.time_from_start), tuple(float(v) for v in p.positions),
                        tuple(float(v) for v in p.velocities),
                        tuple(float(v) for v in p.accelerations))
        for p in msg.points)
    return Trajectory(tuple(msg.joint_names), points, _seconds(msg.header.stamp),
                      trajectory_id)


def error_code(reason: str) -> int:
    """Return the FollowTrajectory error code of a rejection reason of check_trajectory."""
    if reason.startswith(('unknown joint', 'duplicate joint')):
        return Result.INVALID_JOINTS
    if reason.startswith('old trajectory'):
        return Result.OLD_HEADER_TIMESTAMP
    return Result.INVALID_GOAL


@dataclass
class _Tolerance:
    """Per-joint tolerances by the executor's joint index: (position, velocity); 0 = none."""

    position: dict[int, float] = field(default_factory=dict)
    velocity: dict[int, float] = field(default_factory=dict)

    def violation(self, joints: tuple[str, ...], desired_p: Any, desired_v: Any,
                  actual_p: list[float], actual_v: list[float]) -> str:
        """Return the first violated tolerance as a sentence, or ''."""
        for what, tol, want, have in (('position', self.position, desired_p, actual_p),
                                      ('velocity', self.velocity, desired_v, actual_v)):
            if not have:
                continue
            for j, bound in tol.items():
                err = float(want[j]) - have[j]
                if abs(err) > bound:
                    return (f'joint {joints[j]!r}: {what} error {err:.6g} exceeds the '
                            f'tolerance {bound:g} (desired {float(want[j]):.6g}, actual '
                            f'{have[j]:.6g})')
        return ''


@dataclass
class _Goal:
    """A FollowTrajectory goal: its tolerances and how it ended (set by whoever ends it)."""

    key: str
    path: _Tolerance
    goal: _Tolerance
    goal_time: float
    target: tuple[float, ...] = ()  # commanded positions at the end (the executor's joints)
    target_v: tuple[float, ...] = ()
    start: float = 0.0  # when the trajectory's time began (ROS time, s)
    ended: tuple[int, str] | None = None
    wake: threading.Event = field(default_factory=threading.Event)

    def end(self, code: int, text: str) -> None:
        """Mark the goal ended (by a replacement, a stop or a rejection)."""
        if self.ended is None:
            self.ended = (code, text)
        self.wake.set()


class ExecutorNode(Node):
    """Fixed-rate trajectory executor (node name ``gait_executor``)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('gait_executor', **kwargs)
        self._declare_parameters()
        joints, limits = self._joint_setup()
        self.sampler = TrajectorySampler(joints, limits)
        self._lock = threading.Lock()
        self._mode = ExecutorState.MODE_IDLE
        self._message = ''
        self._rejected = 0
        self._received = 0
        self._accepted = 0
        self._have_state = False
        self._duration = 0.0
        self._joint_msg: JointState | None = None  # the latest /joint_states (actual state)
        self._goal: _Goal | None = None  # the goal the sampler runs
        self._goals: dict[str, _Goal] = {}  # accepted goals not yet executing
        rate = float(self.get_parameter('rate_hz').value)
        self.loop = FixedRateLoop(rate, self._tick)
        state_rate = float(self.get_parameter('state_rate_hz').value)
        self._state_every = max(1, round(rate / state_rate))
        group = MutuallyExclusiveCallbackGroup()
        self.command_pub = self.create_publisher(
            JointState, str(self.get_parameter('command_topic').value), 100)
        self.state_pub = self.create_publisher(ExecutorState, '~/state', 10)
        self.trajectory_sub = self.create_subscription(
            JointTrajectory, str(self.get_parameter('trajectory_topic').value),
            survive(self, 'trajectory', self.trajectory_callback), TRAJECTORY_QOS,
            callback_group=group)
        self.create_subscription(JointState, str(self.get_parameter('joint_state_topic').value),
                                 survive(self, 'joint states', self.joint_state_callback), 10,
                                 callback_group=group)
        self.create_service(Trigger, '~/stop', self.stop_callback,
                            qos_profile=SERVICE_QOS, callback_group=group)
        self.create_service(Trigger, '~/pause', self.pause_callback,
                            qos_profile=SERVICE_QOS, callback_group=group)
        self.create_service(Trigger, '~/resume', self.resume_callback,
                            qos_profile=SERVICE_QOS, callback_group=group)
        self._feedback_period = 1.0 / float(self.get_parameter('feedback_rate_hz').value)
        # Goals are checked and installed one at a time, in arrival order (their own mutually
        # exclusive group: rclpy would take the requests of a reentrant group concurrently);
        # their execute callbacks still wait concurrently, as tasks.
        self.action_server = ActionServer(
            self, FollowTrajectory, '~/follow_trajectory',
            execute_callback=self.execute_callback,
            goal_callback=lambda _: GoalResponse.ACCEPT,
            cancel_callback=lambda _: CancelResponse.ACCEPT,
            handle_accepted_callback=self.handle_accepted_callback,
            goal_service_qos_profile=SERVICE_QOS, result_service_qos_profile=SERVICE_QOS,
            cancel_service_qos_profile=SERVICE_QOS,
            callback_group=MutuallyExclusiveCallbackGroup())
        self._offset = self._ros_now() - time.monotonic()
        self._thread = threading.Thread(target=self.loop.run, name='executor-loop', daemon=True)
        self._thread.start()
        self.get_logger().info(f'executor streaming {", ".join(joints)} at {rate:g} Hz')

    # --- parameters ---------------------------------------------------------------------
    def _declare_parameters(self) -> None:
        self.declare_parameter('rate_hz', 100.0, ParameterDescriptor(
            description='Command rate of /joint_commands (Hz).', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=RATE_RANGE[0],
                                                     to_value=RATE_RANGE[1])]))
        self.declare_parameter('state_rate_hz', 20.0, ParameterDescriptor(
            description='Rate of ~/state (Hz), at most rate_hz.', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=1.0, to_value=1000.0)]))
        self.declare_parameter('robot', '', ParameterDescriptor(
            description='Robot configuration id: joint names and limits when `joints` is '
                        'empty.', read_only=True))
        self.declare_parameter('joints', ['joint1', 'joint2'], ParameterDescriptor(
            description='Joint names commanded, in output order (ignored when robot is set).',
            read_only=True))
        for name, text in (('position_min', 'lower position limits'),
                           ('position_max', 'upper position limits'),
                           ('max_velocity', 'velocity limits (rad/s)'),
                           ('max_acceleration', 'acceleration limits (rad/s^2)')):
            self.declare_parameter(name, [0.0], ParameterDescriptor(
                description=f'Per-joint {text}; [0.0] or empty = none.', read_only=True))
        self.declare_parameter('feedback_rate_hz', 20.0, ParameterDescriptor(
            description='Rate of the ~/follow_trajectory feedback and tolerance checks (Hz).',
            read_only=True,
            floating_point_range=[FloatingPointRange(from_value=1.0, to_value=200.0)]))
        self.declare_parameter('trajectory_topic', '~/joint_trajectory', ParameterDescriptor(
            description='Trajectory input topic for streaming clients (volatile; a message '
                        'replaces the running trajectory, an empty one holds).',
            read_only=True))
        self.declare_parameter('command_topic', '/joint_commands', ParameterDescriptor(
            description='Joint command output topic.', read_only=True))
        self.declare_parameter('joint_state_topic', '/joint_states', ParameterDescriptor(
            description='Measured joint states (initial commanded state).', read_only=True))

    def _joint_setup(self) -> tuple[list[str], dict[str, JointLimit]]:
        robot = str(self.get_parameter('robot').value)
        if robot:
            config = load_robot(robot)
            return list(config.joint_names), {
                j.name: JointLimit(j.limits.position_min, j.limits.position_max,
                                   j.limits.velocity, j.limits.acceleration)
                for j in config.joints}
        joints = [str(j) for j in self.get_parameter('joints').value]
        arrays = [list(self.get_parameter(n).value) for n in
                  ('position_min', 'position_max', 'max_velocity', 'max_acceleration')]
        limits: dict[str, JointLimit] = {}
        if all(len(a) == len(joints) for a in arrays):
            for i, name in enumerate(joints):
                limits[name] = JointLimit(arrays[0][i], arrays[1][i], arrays[2][i] or None,
                                          arrays[3][i] or None)
        return joints, limits

    # --- time ---------------------------------------------------------------------------
    def _ros_now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _to_ros(self, monotonic: float) -> float:
        return monotonic + self._offset

    # --- the loop thread ----------------------------------------------------------------
    def _tick(self, deadline: float, index: int) -> None:
        if not self.context.ok():  # shutting down: end the loop quietly
            self.loop.stop()
            return
        try:
            self._stream(deadline, index)
        except Exception as exc:  # the loop never dies: log and go on
            if self.context.ok():
                self.get_logger().error(f'executor tick {index} failed: {exc!r}',
                                        throttle_duration_sec=1.0)
            else:
                self.loop.stop()

    def _stream(self, deadline: float, index: int) -> None:
        now = self._to_ros(deadline)
        with self._lock:
            was_running = self.sampler.running and not self.sampler.paused
            state = self.sampler.sample(now)
            if was_running and not self.sampler.running:
                self._mode = ExecutorState.MODE_IDLE
                self._message = 'completed'
                if self._goal is not None:
                    self._goal.wake.set()
            publish = self._have_state or self._accepted > 0
        if publish:
            msg = JointState()
            # Stamped with the instant the command was sampled for (the tick's deadline on
            # the ROS clock), so a consumer can rebuild the command signal without jitter.
            ns = round(now * 1e9)
            msg.header.stamp.sec = ns // 1_000_000_000
            msg.header.stamp.nanosec = ns % 1_000_000_000
            msg.name = list(self.sampler.joint_names)
            msg.position = state.positions.tolist()
            msg.velocity = state.velocities.tolist()
            self.command_pub.publish(msg)
        if index % self._state_every == 0:
            self.state_pub.publish(self.state_msg())

    def state_msg(self) -> ExecutorState:
        """Return the current ExecutorState."""
        stats = self.loop.stats()
        with self._lock:
            msg = ExecutorState(
                mode=self._mode, mode_name=MODE_NAMES[self._mode],
                trajectory_id=self.sampler.trajectory_id,
                progress=float(self.sampler.last_progress), rate_hz=self.loop.rate_hz,
                ticks=stats.ticks, misses=stats.misses, lateness_p50=stats.lateness_p50,
                lateness_p99=stats.lateness_p99, lateness_max=stats.lateness_max,
                duration=self._duration, message=self._message, rejected=self._rejected)
        msg.header.stamp = self.get_clock().now().to_msg()
        return msg

    # --- callbacks ----------------------------------------------------------------------
    def joint_state_callback(self, msg: JointState) -> None:
        """Keep the latest joint state; start the commanded state from the first one."""
        self._joint_msg = msg
        if self._have_state:
            return
        measured = dict(zip(msg.name, msg.position, strict=False))
        if not all(n in measured for n in self.sampler.joint_names):
            return
        with self._lock:
            if not self.sampler.running:
                self.sampler.reset([float(measured[n]) for n in self.sampler.joint_names])
            self._have_state = True

    def _install(self, traj: Trajectory) -> str:
        """Hand ``traj`` to the sampler (call with the lock held); return '' or the reason."""
        reason = self.sampler.set_trajectory(traj, self._ros_now())
        if reason:
            self._rejected += 1
            self._message = f'rejected: {reason}'
        else:
            self._accepted += 1
            self._mode = ExecutorState.MODE_RUNNING
            self._message = 'accepted'
            self._duration = traj.points[-1].time_from_start
        return reason

    def _end_goal(self, code: int, text: str) -> None:
        """End the running goal, if any, with ``code`` (call with the lock held)."""
        if self._goal is not None:
            self._goal.end(code, text)
            self._goal = None

    def _hold(self, message: str) -> list[float]:
        """Drop the trajectory, hold the commanded position (lock held); return it."""
        self.sampler.hold(self._ros_now())
        self._mode = ExecutorState.MODE_HOLDING
        self._message = message
        return self.sampler.current().positions.tolist()

    def _holding(self, held: list[float]) -> str:
        return f'holding {dict(zip(self.sampler.joint_names, held, strict=True))}'

    def trajectory_callback(self, msg: JointTrajectory) -> None:
        """
        Replace the running trajectory (and goal) by a streamed one; an empty one holds.

        A rejected trajectory is logged with its reason; the running one goes on.
        """
        topic = self.trajectory_sub.topic_name  # resolved (and remapped)
        with self._lock:
            self._received += 1
            trajectory_id = f'topic-{self._received}'
            if not msg.points:
                held = self._hold('stopped (an empty trajectory)')
                self._end_goal(Result.PREEMPTED, f'stopped by an empty trajectory on {topic}; '
                               f'{self._holding(held)}')
                reason, traj = '', None
            else:
                traj = trajectory_from_msg(msg, trajectory_id)
                reason = self._install(traj)
                if not reason:
                    self._end_goal(Result.PREEMPTED,
                                   f'replaced by the trajectory {trajectory_id} on {topic}')
        if traj is None:
            self.get_logger().info(f'{trajectory_id}: empty trajectory: holding')
        elif reason:
            self.get_logger().warning(f'trajectory {trajectory_id} rejected: {reason}')
        else:
            self.get_logger().info(f'trajectory {trajectory_id} accepted '
                                   f'({len(traj.points)} points, {self._duration:.3f} s)')

    # --- the action ---------------------------------------------------------------------
    def _tolerances(self, tolerances: Any) -> tuple[_Tolerance, int, str]:
        """Return the tolerances by joint index, or the error code and reason."""
        out = _Tolerance()
        names = self.sampler.joint_names
        for tol in tolerances:
            if tol.name not in names:
                return out, Result.INVALID_JOINTS, (
                    f'tolerance for an unknown joint {tol.name!r}; known joints: '
                    f'{", ".join(names)}')
            for what, value in (('position', tol.position), ('velocity', tol.velocity),
                                ('acceleration', tol.acceleration)):
                if not math.isfinite(value):
                    return out, Result.INVALID_GOAL, (
                        f'joint {tol.name!r}: non-finite {what} tolerance {value!r}')
            j = names.index(tol.name)
            if tol.position > 0.0:
                out.position[j] = float(tol.position)
            if tol.velocity > 0.0:
                out.velocity[j] = float(tol.velocity)
        return out, 0, ''

    def _check_goal(self, request: Any, key: str) -> _Goal:
        """Check a goal's tolerances and install its trajectory (lock held)."""
        path, code, reason = self._tolerances(request.path_tolerance)
        goal, code2, reason2 = self._tolerances(request.goal_tolerance)
        goal_time = _seconds(request.goal_time_tolerance)
        record = _Goal(key, path, goal, goal_time)
        if code or code2:
            record.end(code or code2, reason or reason2)
        elif not math.isfinite(goal_time) or goal_time < 0.0:
            record.end(Result.INVALID_GOAL,
                       f'goal_time_tolerance must be >= 0, got {goal_time!r} s')
        if record.ended is not None:
            self._rejected += 1
            self._message = f'rejected: {record.ended[1]}'
            return record
        traj = trajectory_from_msg(request.trajectory, key)
        now = self._ros_now()
        if 0.0 < traj.stamp < now and not check_trajectory(traj, self.sampler.joint_names,
                                                           self.sampler.limits, now):
            # Late (a slow goal round trip): start now from the first knot, never mid-path.
            traj = dataclasses.replace(traj, stamp=now)
        record.start = traj.stamp if traj.stamp > 0.0 else now
        reason = self._install(traj)
        if reason:
            record.end(error_code(reason), reason)
            return record
        last = traj.points[-1]
        target = self.sampler.target
        record.target = tuple(float(v) for v in target) if target is not None else ()
        target_v = [0.0] * len(self.sampler.joint_names)
        for name, v in zip(traj.joint_names, last.velocities, strict=False):
            target_v[self.sampler.joint_names.index(name)] = v
        record.target_v = tuple(target_v)
        self._end_goal(Result.PREEMPTED, f'replaced by the newer goal {key}')
        self._goal = record
        return record

    def handle_accepted_callback(self, handle: Any) -> None:
        """Check the goal and start it at once (replacing the running one), then execute."""
        key = bytes(handle.goal_id.uuid).hex()
        with self._lock:
            record = self._check_goal(handle.request, key)
            self._goals[key] = record
        if record.ended is not None:
            self.get_logger().warning(f'goal {key} rejected: {record.ended[1]}')
        else:
            self.get_logger().info(f'goal {key} accepted '
                                   f'({len(handle.request.trajectory.points)} points, '
                                   f'{self._duration:.3f} s)')
        handle.execute()

    def _actual(self) -> tuple[list[float], list[float]]:
        """Return the measured positions and velocities of every joint ([] when unknown)."""
        msg = self._joint_msg
        if msg is None:
            return [], []
        index = {n: i for i, n in enumerate(msg.name)}
        if not all(n in index and index[n] < len(msg.position)
                   for n in self.sampler.joint_names):
            return [], []
        positions = [float(msg.position[index[n]]) for n in self.sampler.joint_names]
        velocities = [float(msg.velocity[index[n]]) for n in self.sampler.joint_names] \
            if len(msg.velocity) == len(msg.name) else []
        return positions, velocities

    def _feedback(self, handle: Any, desired: Any, actual: tuple[list[float], list[float]],
                  progress: float, paused: bool, start: float = 0.0) -> None:
        positions, velocities = actual
        fb = FollowTrajectory.Feedback(joint_names=list(self.sampler.joint_names),
                                       progress=float(progress), paused=paused)
        fb.header.stamp = self.get_clock().now().to_msg()
        if start > 0.0:
            ns = round(start * 1e9)
            fb.start.sec, fb.start.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
        fb.desired = JointTrajectoryPoint(positions=desired.positions.tolist(),
                                          velocities=desired.velocities.tolist(),
                                          accelerations=desired.accelerations.tolist())
        fb.actual = JointTrajectoryPoint(positions=positions, velocities=velocities)
        if positions:
            fb.error = JointTrajectoryPoint(
                positions=[float(d) - a for d, a in zip(desired.positions, positions,
                                                        strict=True)],
                velocities=[float(d) - a for d, a in zip(desired.velocities, velocities,
                                                         strict=True)] if velocities else [])
        handle.publish_feedback(fb)

    def execute_callback(self, handle: Any) -> Any:
        """Follow a goal until it ends: feedback, tolerance checks, cancel holds."""
        key = bytes(handle.goal_id.uuid).hex()
        with self._lock:
            record = self._goals.pop(key, None)
            if record is None:  # executed without handle_accepted_callback
                record = self._check_goal(handle.request, key)
        ended_at: float | None = None
        next_feedback = 0.0
        while True:
            record.wake.clear()
            cancel = handle.is_cancel_requested or not self.context.ok()
            with self._lock:
                ended = record.ended
                if ended is None and cancel:
                    held = self._hold('canceled')
                    self._end_goal(Result.CANCELED, f'canceled; {self._holding(held)}')
                    ended = record.ended
                if ended is None and self._goal is not record:  # cannot be: safe anyway
                    ended = (Result.PREEMPTED, 'replaced')
                ours = ended is None
                running = ours and self.sampler.running
                paused = running and self.sampler.paused
                desired = self.sampler.current()
            if ended is not None:
                return self._finish(handle, key, *ended)
            now = time.monotonic()
            actual = self._actual()
            if now >= next_feedback:
                self._feedback(handle, desired, actual, desired.progress, paused, record.start)
                next_feedback = now + self._feedback_period
            positions, velocities = actual
            if running:
                bad = record.path.violation(self.sampler.joint_names, desired.positions,
                                            desired.velocities, positions, velocities)
                if bad:
                    with self._lock:
                        if self._goal is record:
                            held = self._hold('path tolerance violated')
                            self._end_goal(Result.PATH_TOLERANCE_VIOLATED,
                                           f'path tolerance violated: {bad}; '
                                           f'{self._holding(held)}')
                    continue
            else:  # the trajectory's time is over: the goal tolerance decides
                ended_at = now if ended_at is None else ended_at
                bad = self._goal_violation(record, positions, velocities)
                if not bad or (record.goal_time > 0.0 and now - ended_at > record.goal_time):
                    with self._lock:
                        if self._goal is record:
                            self._goal = None
                            record.end(*((Result.GOAL_TOLERANCE_VIOLATED,
                                          f'goal tolerance violated {record.goal_time:g} s '
                                          f'after the end: {bad}') if bad
                                         else (Result.SUCCESSFUL, 'completed')))
                    continue
            record.wake.wait(self._feedback_period / 2)

    def _goal_violation(self, record: _Goal, positions: list[float],
                        velocities: list[float]) -> str:
        """Return why the actual state is not within the goal tolerance ('' when it is)."""
        if not record.goal.position and not record.goal.velocity:
            return ''
        if not positions:
            return 'no /joint_states naming every joint'
        if record.goal.velocity and not velocities:
            return 'no joint velocities in /joint_states'
        return record.goal.violation(self.sampler.joint_names, record.target,
                                     record.target_v, positions, velocities)

    def _finish(self, handle: Any, key: str, code: int, text: str) -> Any:
        """End the goal handle by its error code; return the result."""
        try:
            if code == Result.SUCCESSFUL:
                handle.succeed()
            elif code == Result.CANCELED and handle.is_cancel_requested:
                handle.canceled()
            else:
                handle.abort()
        except Exception as exc:  # the node is going down: still answer
            self.get_logger().warning(f'goal {key}: cannot end the goal handle: {exc!r}')
        if code != Result.SUCCESSFUL:
            self.get_logger().info(f'goal {key} ended: {text}')
        return Result(error_code=int(code), error_string=text)

    def stop_callback(self, request: Trigger.Request,
                      response: Trigger.Response) -> Trigger.Response:
        """Drop the trajectory (a running goal ends) and hold the commanded position."""
        with self._lock:
            held = self._hold('stopped')
            self._end_goal(Result.PREEMPTED, f'stopped by ~/stop; {self._holding(held)}')
        response.success = True
        response.message = self._holding(held)
        return response

    def pause_callback(self, request: Trigger.Request,
                       response: Trigger.Response) -> Trigger.Response:
        """Freeze the running trajectory in place."""
        with self._lock:
            ok = self.sampler.pause(self._ros_now())
            if ok:
                self._mode = ExecutorState.MODE_PAUSED
                self._message = 'paused'
            already = self.sampler.paused
        response.success = ok
        response.message = 'paused' if ok else (
            'already paused (resume continues the trajectory)' if already
            else 'nothing to pause: no trajectory is running')
        return response

    def resume_callback(self, request: Trigger.Request,
                        response: Trigger.Response) -> Trigger.Response:
        """Continue a paused trajectory."""
        with self._lock:
            ok = self.sampler.resume(self._ros_now())
            if ok:
                self._mode = ExecutorState.MODE_RUNNING
                self._message = 'resumed'
            running = self.sampler.running
        response.success = ok
        response.message = 'resumed' if ok else (
            'nothing to resume: the trajectory is running, not paused' if running
            else 'nothing to resume: no trajectory is running')
        return response

    def shutdown(self) -> None:
        """Stop the loop thread."""
        self.loop.stop()
        self._thread.join(timeout=2.0)


def main(args: list[str] | None = None) -> None:
    """Run the executor node until Ctrl-C or SIGTERM."""
    # Threads: the subscriptions and services, the goal requests, and a waiting execute
    # callback per goal (a preempted one ends within a feedback period).
    spin_node(ExecutorNode, args, num_threads=4, before_destroy=ExecutorNode.shutdown)


if __name__ == '__main__':
    main()
