"""
The mock bridge ``mock_bridge``: the digital twin of a robot, in place of the serial bridge.

Subscribes ``/joint_commands`` (sensor_msgs/JointState, positions and velocities, matched by
name); publishes ``/joint_states`` (simulated joints: first-order lag ``lag`` seconds, 0 =
ideal, within the robot's limits) and ``/odom`` (nav_msgs/Odometry: the body pose integrated
with the mechanics core from the simulated joint trajectory, momentum included, and the body
velocity as the twist in the body frame ``base_link``). For SO(2) and SO(3) fibers the pose is
an orientation (position zero). The twin is the reduced one (:mod:`servo_bridge.twin`) or
MuJoCo (:mod:`servo_bridge.physics_twin`, a multibody model built from the system
description), chosen by the robot file's ``twin`` section or the ``twin`` parameter; this
node only converts messages and keeps time. A robot file or twin that cannot be built ends
the node with one line (``mock_bridge: <file>: <key>: <problem>``). The MuJoCo twin takes
its step, friction and servo bandwidth from the robot file; ``lag`` and ``substep`` are the
reduced twin's.
"""

from __future__ import annotations

import math
import threading
from typing import Any

from gait_common.robot_config import load_robot
from gait_common.robot_file import RobotConfigError
from gait_common.twin_schema import twin_model
from gait_common.text import elide
from gait_common.ros import spin_node, survive
from gait_mechanics.poses import to_pose_fields, twist_from_body_velocity
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
import rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState
from servo_bridge.physics_twin import PhysicsJointTwin
from servo_bridge.twin import DigitalTwin, JointMap, TwinError, TwinState

__all__ = ['IDLE_AFTER', 'MockBridgeNode', 'fiber_quaternion', 'main']

#: Allowed ``lag`` (s); ``gaitctl up --lag`` checks it before starting the node.
LAG_RANGE = (0.0, 10.0)
#: Seconds without commands after which the twin advances on its own (coasting, holding).
IDLE_AFTER = 0.5
#: Queue depth of the command subscription and the state publishers: a twin that stalls for
#: a moment (a loaded machine) still takes every command and publishes every state, so the
#: recorded odometry has no gaps (the body motion itself is integrated on command stamps).
_DEPTH = 200


def fiber_quaternion(group: str, pose: Any) -> tuple[float, float, float, float]:
    """
    Return the orientation quaternion (x, y, z, w) of a fiber pose.

    SE(2) (x, y, theta) and SO(2) (theta): a rotation by theta about z. SO(3)
    (alpha, beta, gamma) with L_g = Rz(gamma) Ry(beta) Rx(alpha) (errata): that rotation
    (:func:`gait_mechanics.poses.to_pose_fields`).
    """
    return to_pose_fields(group, pose).quaternion


class MockBridgeNode(Node):
    """Digital twin of one robot configuration (node name ``mock_bridge``)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('mock_bridge', **kwargs)
        self.declare_parameter('robot', '', ParameterDescriptor(
            description='Robot configuration id (gait_bringup/config/robots/<robot>.yaml).',
            read_only=True))
        self.declare_parameter('lag', 0.0, ParameterDescriptor(
            description='First-order actuator time constant (s); 0 = ideal joints.',
            read_only=True,
            floating_point_range=[FloatingPointRange(from_value=LAG_RANGE[0],
                                                     to_value=LAG_RANGE[1])]))
        self.declare_parameter('substep', 0.001, ParameterDescriptor(
            description='Integration step of the twin (s).', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=1e-5, to_value=0.05)]))
        self.declare_parameter('idle_rate_hz', 20.0, ParameterDescriptor(
            description='Rate at which the twin advances and publishes when no commands '
                        'arrive (the body may still coast).', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=1.0, to_value=1000.0)]))
        self.declare_parameter('odom_frame', 'odom', ParameterDescriptor(read_only=True))
        self.declare_parameter('base_frame', 'base_link', ParameterDescriptor(read_only=True))
        self.declare_parameter('twin', '', ParameterDescriptor(
            description='The twin: reduced or mujoco (empty: the robot file\'s twin.model).',
            read_only=True))
        robot = str(self.get_parameter('robot').value)
        if not robot:
            raise SystemExit('mock_bridge: parameter robot is required '
                             '(--ros-args -p robot:=sim_vi_snakeboard)')
        # sympy: imported once the node starts; built-ins and user systems alike
        from gait_mechanics.registry import load_system

        try:
            self.config = load_robot(robot)
            override = str(self.get_parameter('twin').value)
            self.twin_model = twin_model(override, 'parameter twin') if override else \
                self.config.twin.model
        except RobotConfigError as exc:
            raise SystemExit(f'mock_bridge: {exc}') from None
        model = load_system(self.config.system, params=dict(self.config.parameters) or None,
                            parameter_set=self.config.parameter_set)
        self.group_name = model.group.name
        joints = self.config.joints
        joint_map = JointMap(
            tuple(j.name for j in joints), tuple(j.gain for j in joints),
            tuple(j.offset for j in joints),
            tuple(j.limits.position_min for j in joints),
            tuple(j.limits.position_max for j in joints),
            tuple(j.limits.velocity for j in joints))
        initial = [min(max(0.0, j.limits.position_min), j.limits.position_max) for j in joints]
        self.twin: DigitalTwin | PhysicsJointTwin
        if self.twin_model == 'mujoco':
            settings = self.config.twin
            try:
                self.twin = PhysicsJointTwin(
                    self.config.system, joint_map, params=dict(self.config.parameters) or None,
                    parameter_set=self.config.parameter_set, friction=settings.friction,
                    timestep=settings.timestep, servo_bandwidth=settings.servo_bandwidth,
                    initial_joints=initial)
            except TwinError as exc:
                where = self.config.path or robot
                raise SystemExit(f'mock_bridge: {where}: twin mujoco: {exc}') from None
            if float(self.get_parameter('lag').value) > 0.0:
                self.get_logger().warning(
                    'lag is ignored by the MuJoCo twin: its servos have their own dynamics '
                    '(twin.servo_bandwidth of the robot file)')
        else:
            self.twin = DigitalTwin(model, joint_map,
                                    lag=float(self.get_parameter('lag').value),
                                    substep=float(self.get_parameter('substep').value),
                                    initial_joints=initial)
        self.fiber_coordinates = tuple(model.fiber_coordinates)
        self._lock = threading.Lock()
        self._last_command_wall = -math.inf
        self._last_idle_wall = -math.inf
        self._warned = False
        self.joint_pub = self.create_publisher(JointState, '/joint_states', _DEPTH)
        self.odom_pub = self.create_publisher(Odometry, '/odom', _DEPTH)
        self.create_subscription(JointState, '/joint_commands',
                                 survive(self, '/joint_commands', self.command_callback), _DEPTH)
        period = 1.0 / float(self.get_parameter('idle_rate_hz').value)
        self._idle_period = period
        self.create_timer(period, survive(self, 'idle tick', self.idle_callback))
        self.twin.advance(self._now())
        self._publish(self.twin.state())
        self.get_logger().info(
            f'mock bridge for {robot} ({self.config.system}, {self.group_name}), twin '
            f'{self._twin_text()}')

    def _twin_text(self) -> str:
        if self.twin_model == 'mujoco':
            s = self.config.twin
            return f'mujoco (friction {s.friction:g}, step {s.timestep:g} s)'
        return f'reduced, lag {self.twin.lag:g} s'

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def command_callback(self, msg: JointState) -> None:
        """Advance the twin to the command's stamp, take the command, publish."""
        names = list(msg.name)
        try:
            index = [names.index(n) for n in self.twin.joints.names]
        except ValueError:
            if not self._warned:
                self.get_logger().warning(
                    f'ignoring /joint_commands naming {elide(names)}; expected '
                    f'{list(self.twin.joints.names)}')
                self._warned = True
            return
        if len(msg.position) != len(names) or len(msg.velocity) not in (0, len(names)):
            self.get_logger().warning(
                f'ignoring /joint_commands with {len(names)} names, {len(msg.position)} '
                f'positions and {len(msg.velocity)} velocities (positions must match the '
                'names; velocities too, or be empty)', throttle_duration_sec=1.0)
            return
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if stamp <= 0.0:
            stamp = self._now()
        positions = [float(msg.position[i]) for i in index]
        velocities = [float(msg.velocity[i]) for i in index] if msg.velocity else None
        if not all(math.isfinite(v) for v in positions + (velocities or [])):
            self.get_logger().warning(
                f'ignoring /joint_commands with a value that is not finite: {positions}, '
                f'velocities {velocities}', throttle_duration_sec=1.0)
            return
        with self._lock:
            try:
                state = self.twin.command(stamp, positions, velocities)
            except TwinError as exc:
                self.get_logger().warning(f'bad command: {exc}',
                                          throttle_duration_sec=1.0)
                return
            self._last_command_wall = self._now()
        self._publish(state)

    def idle_callback(self) -> None:
        """Advance the twin (coasting) and publish when no commands arrive."""
        now = self._now()
        last, self._last_idle_wall = self._last_idle_wall, now
        if now - last > 3.0 * self._idle_period:
            # This process was stalled (a loaded machine): commands may be queued behind this
            # tick. Let them in first rather than publish a hold the robot never made.
            return
        # Only when the commands have stopped (not a DDS hiccup). A late command stamped
        # inside a stretch the twin advanced on its own still replays it (twin.REVISION_WINDOW).
        if now - self._last_command_wall < max(IDLE_AFTER, 2.0 * self._idle_period):
            return
        with self._lock:
            state = self.twin.advance(now)
        self._publish(state)

    def _publish(self, state: TwinState) -> None:
        sec = math.floor(state.time)
        stamp = rclpy.time.Time(seconds=sec, nanoseconds=int((state.time - sec) * 1e9)).to_msg()
        js = JointState()
        js.header.stamp = stamp
        js.name = list(self.twin.joints.names)
        js.position = [float(v) for v in state.joint_positions]
        js.velocity = [float(v) for v in state.joint_velocities]
        self.joint_pub.publish(js)
        odom = Odometry()
        odom.header.stamp = stamp
        odom.header.frame_id = str(self.get_parameter('odom_frame').value)
        odom.child_frame_id = str(self.get_parameter('base_frame').value)
        pose, xi = state.pose, state.body_velocity
        if not (all(math.isfinite(v) for v in pose) and all(math.isfinite(v) for v in xi)):
            self.get_logger().error('the twin reached a singular shape (non-finite motion)',
                                    throttle_duration_sec=1.0)
            return
        fields = to_pose_fields(self.group_name, pose)
        linear, angular = twist_from_body_velocity(self.group_name, xi)
        odom.pose.pose.position.x, odom.pose.pose.position.y = fields.x, fields.y
        (odom.pose.pose.orientation.x, odom.pose.pose.orientation.y,
         odom.pose.pose.orientation.z, odom.pose.pose.orientation.w) = fields.quaternion
        tw = odom.twist.twist
        tw.linear.x, tw.linear.y, tw.linear.z = (float(v) for v in linear)
        tw.angular.x, tw.angular.y, tw.angular.z = (float(v) for v in angular)
        self.odom_pub.publish(odom)


def main(args: list[str] | None = None) -> None:
    """Run the mock bridge until Ctrl-C or SIGTERM."""
    spin_node(MockBridgeNode, args)


if __name__ == '__main__':
    main()
