"""
The executor node ``gait_executor``: streams a joint trajectory at a fixed rate.

Subscribes ``trajectory_topic`` (default ``/gait_planner/joint_trajectory``, reliable +
transient local; remappable by the parameter or a ``--ros-args -r`` remap) and ``/joint_states``
(the commanded state starts from the first measurement); publishes ``/joint_commands``
(sensor_msgs/JointState with positions and velocities) at ``rate_hz`` from a dedicated thread
that sleeps to absolute monotonic deadlines (:mod:`gait_executor.loop`), and ``~/state``
(gait_interfaces/ExecutorState) at ``state_rate_hz``. Services ``~/stop`` (hold position),
``~/pause`` and ``~/resume`` (std_srvs/Trigger). Sampling and the trajectory checks live in
the pure :class:`gait_executor.sampler.TrajectorySampler`; a rejected trajectory is logged with
its reason and the loop goes on.
"""

from __future__ import annotations

import threading
import time
from typing import Any

from gait_executor.loop import FixedRateLoop
from gait_executor.sampler import JointLimit, Trajectory, TrajectoryPoint, TrajectorySampler
from gait_interfaces.msg import ExecutorState
from gait_common.robot_config import load_robot
from gait_common.ros import SERVICE_QOS, spin_node, survive
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

__all__ = ['ExecutorNode', 'main', 'trajectory_from_msg']

TRAJECTORY_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
MODE_NAMES = {ExecutorState.MODE_IDLE: 'idle', ExecutorState.MODE_RUNNING: 'running',
              ExecutorState.MODE_PAUSED: 'paused', ExecutorState.MODE_HOLDING: 'holding'}

#: Allowed ``rate_hz`` (Hz); ``gaitctl up --rate`` checks it before starting the node.
RATE_RANGE = (10.0, 1000.0)


def _seconds(stamp: Any) -> float:
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9


def trajectory_from_msg(msg: JointTrajectory, fallback_id: str) -> Trajectory:
    """Return the sampler's Trajectory of a JointTrajectory (header.frame_id = its id)."""
    points = tuple(
        TrajectoryPoint(_seconds(p.time_from_start), tuple(float(v) for v in p.positions),
                        tuple(float(v) for v in p.velocities),
                        tuple(float(v) for v in p.accelerations))
        for p in msg.points)
    return Trajectory(tuple(msg.joint_names), points, _seconds(msg.header.stamp),
                      msg.header.frame_id or fallback_id)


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
        rate = float(self.get_parameter('rate_hz').value)
        self.loop = FixedRateLoop(rate, self._tick)
        state_rate = float(self.get_parameter('state_rate_hz').value)
        self._state_every = max(1, round(rate / state_rate))
        group = MutuallyExclusiveCallbackGroup()
        self.command_pub = self.create_publisher(
            JointState, str(self.get_parameter('command_topic').value), 100)
        self.state_pub = self.create_publisher(ExecutorState, '~/state', 10)
        self.create_subscription(JointTrajectory,
                                 str(self.get_parameter('trajectory_topic').value),
                                 survive(self, 'trajectory', self.trajectory_callback),
                                 TRAJECTORY_QOS, callback_group=group)
        self.create_subscription(JointState, str(self.get_parameter('joint_state_topic').value),
                                 survive(self, 'joint states', self.joint_state_callback), 10,
                                 callback_group=group)
        self.create_service(Trigger, '~/stop', self.stop_callback,
                            qos_profile=SERVICE_QOS, callback_group=group)
        self.create_service(Trigger, '~/pause', self.pause_callback,
                            qos_profile=SERVICE_QOS, callback_group=group)
        self.create_service(Trigger, '~/resume', self.resume_callback,
                            qos_profile=SERVICE_QOS, callback_group=group)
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
        self.declare_parameter('trajectory_topic', '/gait_planner/joint_trajectory',
                               ParameterDescriptor(description='Trajectory input topic.',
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
        """Start the commanded state from the first measured joint state."""
        if self._have_state:
            return
        measured = dict(zip(msg.name, msg.position, strict=False))
        if not all(n in measured for n in self.sampler.joint_names):
            return
        with self._lock:
            if not self.sampler.running:
                self.sampler.reset([float(measured[n]) for n in self.sampler.joint_names])
            self._have_state = True

    def trajectory_callback(self, msg: JointTrajectory) -> None:
        """Accept or reject an incoming trajectory (a rejection is logged with its reason)."""
        with self._lock:
            self._received += 1
            traj = trajectory_from_msg(msg, f'trajectory-{self._received}')
            reason = self.sampler.set_trajectory(traj, self._ros_now())
            if reason:
                self._rejected += 1
                self._message = f'rejected: {reason}'
            else:
                self._accepted += 1
                self._mode = ExecutorState.MODE_RUNNING
                self._message = 'accepted'
                self._duration = traj.points[-1].time_from_start
        if reason:
            self.get_logger().warning(f'trajectory {traj.trajectory_id!r} rejected: {reason}')
        else:
            self.get_logger().info(f'trajectory {traj.trajectory_id!r} accepted '
                                   f'({len(traj.points)} points, {self._duration:.3f} s)')

    def stop_callback(self, request: Trigger.Request,
                      response: Trigger.Response) -> Trigger.Response:
        """Drop the trajectory and hold the commanded position."""
        with self._lock:
            self.sampler.hold(self._ros_now())
            self._mode = ExecutorState.MODE_HOLDING
            self._message = 'stopped'
            held = self.sampler.current().positions.tolist()
        response.success = True
        response.message = f'holding {dict(zip(self.sampler.joint_names, held, strict=True))}'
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
    spin_node(ExecutorNode, args, num_threads=2, before_destroy=ExecutorNode.shutdown)


if __name__ == '__main__':
    main()
