"""
The serial bridge node ``servo_bridge`` (an rclpy lifecycle node).

Lifecycle: *configure* loads the robot configuration, opens the port and checks that the
controller answers (failing with a message that names the bad key or the port); *activate*
streams ``/joint_commands`` to the controller; *deactivate* holds the servos / brakes the
motors; *cleanup* closes the port. With ``autostart`` (default true) the node configures and
activates itself at start, so ``gaitctl up ROBOT`` only has to start it.

Topics: subscribes ``/joint_commands`` (sensor_msgs/JointState, keep-last 1); publishes
``/joint_states`` only while the link is up and the controller answers: ``header.frame_id``
is ``measured`` when the positions are the controller's read-back, ``commanded`` when they are
the last command written because no read-back is fresh (an estimate, given only after the
controller has answered a read-back on the current connection). While the link is lost
nothing is published: a consumer takes any JointState as the robot's state, so stale or
echoed positions must not look like one. ``/diagnostics`` carries the link (up/down,
controller, error counters, read-back rate, CRC errors, watchdog, ``joint_states_source``
``measured``/``commanded``/``none``); a lost link and its return are also logged (WARN / INFO,
naming the port) and published on ``/diagnostics`` at once. Service ``~/estop``
(std_srvs/Trigger): hold/brake now and ignore commands until the node is deactivated and
activated again. Watchdog: no command for the robot's ``hardware.command_timeout`` -> hold /
brake. No protocol bytes live here (see :mod:`servo_bridge.drivers`,
:mod:`servo_bridge.transport`).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import sys
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from gait_common.names import LINK_STATUS_NAME
from gait_common.hardware_schema import HardwareConfig
from gait_common.robot_config import load_robot, RobotConfigError
from gait_common.text import elide
from gait_common.ros import SERVICE_QOS, spin_node, survive
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from .drivers import driver_class, make_driver
from .mapping import JointLimit, MotionLimiter
from .transport import ControllerLink, LinkStatus, SerialTransport

__all__ = ['BridgeNode', 'RobotSetup', 'load_setup', 'main']


@dataclass(frozen=True)
class RobotSetup:
    """What the bridge needs of a robot configuration."""

    robot: str
    joint_names: tuple[str, ...]
    limits: tuple[JointLimit, ...]
    hardware: HardwareConfig


def load_setup(robot: str, port: str = '') -> RobotSetup:
    """
    Load a robot configuration (id or path, its hardware section validated with the rest).

    :param robot: a robot id (a file of gait_bringup's ``config/robots``) or a file path.
    :param port: An override of the file's ``hardware.port`` ('' = the file's).

    :raises RobotConfigError: Naming the file and the bad key, or a protocol without a
        driver here (``mock``).
    """
    if not robot:
        raise RobotConfigError("robot: parameter 'robot' is empty; give a robot id or a "
                               'configuration file.')
    config = load_robot(robot)
    limits = tuple(JointLimit(j.limits.position_min, j.limits.position_max,
                              j.limits.velocity, j.limits.acceleration) for j in config.joints)
    hardware = config.hardware
    try:
        driver_class(hardware)
    except RobotConfigError as exc:
        raise RobotConfigError(f'{config.path}: {exc}') from None
    if port:
        hardware = hardware.with_port(port)
    return RobotSetup(config.robot, tuple(config.joint_names), limits, hardware)


class BridgeNode(LifecycleNode):
    """Lifecycle node between ``/joint_commands`` and a servo or motor controller."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters, the diagnostics publisher and the estop service."""
        super().__init__('servo_bridge', **kwargs)
        self._declare_parameters()
        self.setup: RobotSetup | None = None
        self.link: ControllerLink | None = None
        self.error = ''
        self._index: dict[str, int] = {}
        self._commands = 0
        self._rejected = 0
        self._usable = False  # the link is up and the controller answers (last seen)
        self._usable_since = 0.0  # monotonic time it was last seen becoming usable
        self._sub: Any = None
        self._states_pub: Any = None
        self._states_timer: Any = None
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        diag_hz = float(self.get_parameter('diagnostics_hz').value)
        self._diag_timer = self.create_timer(
            1.0 / max(0.1, diag_hz), survive(self, 'diagnostics tick', self.diagnostics_callback))
        self._estop_srv = self.create_service(Trigger, '~/estop', self.estop_callback,
                                              qos_profile=SERVICE_QOS)

    def _declare_parameters(self) -> None:
        self.declare_parameter('robot', '', ParameterDescriptor(
            description='Robot configuration: an id (gait_bringup/config/robots/<id>.yaml) or '
                        'a path to a robot file; read at configure.'))
        self.declare_parameter('port', '', ParameterDescriptor(
            description="Override of the robot file's hardware.port: a device path, a "
                        "pyserial URL or an emulator's pty; empty = the file's port."))
        self.declare_parameter('autostart', True, ParameterDescriptor(
            description='Configure and activate at start.', read_only=True))
        self.declare_parameter('publish_hz', 0.0, ParameterDescriptor(
            description="Rate of /joint_states; 0 = the robot file's hardware.readback_hz.",
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1000.0)]))
        self.declare_parameter('diagnostics_hz', 4.0, ParameterDescriptor(
            description='Rate of /diagnostics.', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=100.0)]))
        self.declare_parameter('connect_timeout', 3.0, ParameterDescriptor(
            description='Seconds configure waits for the controller to answer.',
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=60.0)]))

    # --- lifecycle ----------------------------------------------------------------------
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Load the configuration, open the port, check that the controller answers."""
        robot = str(self.get_parameter('robot').value)
        port = str(self.get_parameter('port').value)
        try:
            setup = load_setup(robot, port)
        except (ValueError, OSError) as exc:
            return self._fail(f'configure failed: {exc}')
        hw = setup.hardware
        transport = SerialTransport(hw.port, hw.baud, reply_timeout=hw.reply_timeout)
        link = ControllerLink(transport, make_driver(hw, setup.limits),
                              MotionLimiter(setup.limits), command_timeout=hw.command_timeout,
                              readback_hz=hw.readback_hz)
        link.start()
        deadline = time.monotonic() + float(self.get_parameter('connect_timeout').value)
        while not link.status().link_up and time.monotonic() < deadline:
            time.sleep(0.02)
        status = link.status()
        if not status.link_up:
            link.stop()
            return self._fail(f'configure failed: hardware.port: the {hw.protocol} controller '
                              f'on {hw.port!r} did not answer ({status.last_error or "no reply"})')
        self.setup, self.link, self.error = setup, link, ''
        self._usable, self._usable_since = True, time.monotonic()
        self._index = {name: i for i, name in enumerate(setup.joint_names)}
        qos = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.BEST_EFFORT)
        self._sub = self.create_subscription(
            JointState, '/joint_commands', survive(self, '/joint_commands', self.command_callback),
            qos)
        self._states_pub = self.create_lifecycle_publisher(JointState, '/joint_states', 10)
        hz = float(self.get_parameter('publish_hz').value) or hw.readback_hz
        self._states_timer = self.create_timer(
            1.0 / hz, survive(self, '/joint_states tick', self.states_callback))
        self.get_logger().info(f'configured {setup.robot}: {status.controller} on {hw.port} '
                               f'at {hw.baud} baud' + ('' if hw.calibrated else
                                                       ' (UNCALIBRATED placeholders)'))
        return TransitionCallbackReturn.SUCCESS

    def _fail(self, message: str) -> TransitionCallbackReturn:
        self.error = message
        self.get_logger().error(message)
        self.diagnostics_callback()
        return TransitionCallbackReturn.FAILURE

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start streaming commands."""
        assert self.link is not None
        self.link.set_streaming(True)
        self.get_logger().info('active: streaming /joint_commands')
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop streaming: servos hold, motors brake."""
        if self.link is not None:
            self.link.set_streaming(False)
        self.get_logger().info('inactive: holding')
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Close the port and drop the configuration."""
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Hold and close the port."""
        self._teardown()
        return TransitionCallbackReturn.SUCCESS

    def _teardown(self) -> None:
        if self.link is not None:
            self.link.stop()
            self.link = None
        for timer in (self._states_timer,):
            if timer is not None:
                self.destroy_timer(timer)
        if self._sub is not None:
            self.destroy_subscription(self._sub)
        if self._states_pub is not None:
            self.destroy_lifecycle_publisher(self._states_pub)
        self._sub = self._states_pub = self._states_timer = None
        self.setup = None

    # --- callbacks ------------------------------------------------------------------------
    def command_callback(self, msg: JointState) -> None:
        """Forward a joint command (all joints by name) to the link thread."""
        if self.link is None or self.setup is None:
            return
        n = len(self.setup.joint_names)
        positions: list[float | None] = [None] * n
        velocities = [0.0] * n
        for k, name in enumerate(msg.name):
            i = self._index.get(name)
            if i is None or k >= len(msg.position):
                continue
            positions[i] = float(msg.position[k])
            if k < len(msg.velocity):
                velocities[i] = float(msg.velocity[k])
        if any(p is None or not math.isfinite(p) for p in positions) or \
                not all(math.isfinite(v) for v in velocities):
            self._rejected += 1
            bad = [self.setup.joint_names[i] for i, p in enumerate(positions)
                   if p is None or not math.isfinite(p) or not math.isfinite(velocities[i])]
            self.get_logger().warning(
                f'/joint_commands rejected: missing or not finite joints {bad} '
                f'(got {elide(list(msg.name))})',
                throttle_duration_sec=2.0)
            return
        self._commands += 1
        self.link.submit([float(p) for p in positions if p is not None], velocities)

    def states_callback(self) -> None:
        """Publish ``/joint_states`` (measured, else commanded) while the link is usable."""
        if self.link is None or self.setup is None or self._states_pub is None:
            return
        status = self.link.status()
        self._check_link(status)
        source = self._joint_source(status)
        if source == 'none':
            return
        msg = JointState()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = source
        msg.name = list(self.setup.joint_names)
        if source == 'measured' and status.measured is not None:
            msg.position = list(status.measured.positions)
            if status.measured.velocities is not None:
                msg.velocity = list(status.measured.velocities)
        elif status.commanded is not None:
            msg.position = list(status.commanded)
        self._states_pub.publish(msg)

    def _joint_source(self, status: LinkStatus) -> str:
        """
        Return what ``/joint_states`` may carry now: ``measured``, ``commanded`` or ``none``.

        ``none`` while the link is down or the controller does not answer, and after a
        (re)connection until the controller has answered a read-back: the last command, or
        a read-back of the previous connection, is then no estimate of the robot's state.
        """
        assert self.setup is not None
        if (not (status.link_up and status.answering) or status.measured is None
                or status.measured_stamp < self._usable_since):
            return 'none'
        if time.monotonic() - status.measured_stamp < 3.0 / self.setup.hardware.readback_hz:
            return 'measured'
        return 'commanded' if status.commanded is not None else 'none'

    def _check_link(self, status: LinkStatus) -> None:
        """Log a lost link and its return (naming the port); publish the change at once."""
        assert self.setup is not None
        usable = status.link_up and status.answering
        if usable == self._usable:
            return
        self._usable = usable
        hw = self.setup.hardware
        if usable:
            self._usable_since = time.monotonic()
            self.get_logger().info(
                f'serial link back on {hw.port}: {status.controller} answers again; '
                '/joint_states resumes')
        else:
            why = (status.lost_error or status.last_error or 'port closed') \
                if not status.link_up else 'the controller stopped answering'
            self.get_logger().warning(
                f'serial link lost on {hw.port}: {why}; /joint_states stops until it is back '
                '(reconnecting)')
        self.diagnostics_callback()

    def estop_callback(self, request: Trigger.Request,
                       response: Trigger.Response) -> Trigger.Response:
        """Hold / brake now; commands are ignored until deactivate + activate."""
        if self.link is None:
            response.success = False
            response.message = 'not configured: nothing to stop'
            return response
        self.link.estop()
        self.get_logger().warning('ESTOP: holding; deactivate and activate to resume')
        response.success = True
        response.message = ('estop: servos hold / motors brake; commands ignored until '
                            're-activation')
        return response

    def diagnostics_callback(self) -> None:
        """Publish the link's state and counters on ``/diagnostics``."""
        status_msg = DiagnosticStatus()
        status_msg.name = LINK_STATUS_NAME
        status_msg.hardware_id = ''
        values: dict[str, str] = {'lifecycle': self._state_label()}
        if self.link is None or self.setup is None:
            status_msg.level = DiagnosticStatus.ERROR if self.error else DiagnosticStatus.WARN
            status_msg.message = self.error or 'not configured'
            values['link'] = 'down'
        else:
            hw = self.setup.hardware
            st = self.link.status()
            status_msg.hardware_id = f'{hw.protocol}:{hw.port}'
            if not st.link_up:
                status_msg.level = DiagnosticStatus.ERROR
                status_msg.message = 'link down: ' + (st.lost_error or st.last_error
                                                      or 'reconnecting')
            elif not st.answering:
                status_msg.level = DiagnosticStatus.ERROR
                status_msg.message = 'controller not answering'
            elif st.estopped:
                status_msg.level = DiagnosticStatus.WARN
                status_msg.message = 'estop: holding'
            elif st.watchdog_tripped:
                status_msg.level = DiagnosticStatus.WARN
                status_msg.message = 'watchdog: no command, holding'
            else:
                status_msg.level = DiagnosticStatus.OK
                status_msg.message = 'link up'
            s = st.stats
            values.update({
                'link': 'up' if st.link_up else 'down',
                'answering': str(st.answering).lower(),
                'controller': st.controller, 'robot': self.setup.robot,
                'protocol': hw.protocol, 'port': hw.port, 'baud': str(hw.baud),
                'calibrated': str(hw.calibrated).lower(),
                'joint_states_source': self._joint_source(st),
                'streaming': str(st.streaming).lower(), 'estop': str(st.estopped).lower(),
                'watchdog_tripped': str(st.watchdog_tripped).lower(),
                'watchdog_trips': str(st.watchdog_trips),
                'readback_rate_hz': f'{st.readback_rate:.2f}',
                'commands_received': str(self._commands),
                'commands_rejected': str(self._rejected),
                'frames_written': str(s.frames_written), 'bytes_written': str(s.bytes_written),
                'bytes_read': str(s.bytes_read), 'replies': str(s.replies),
                'timeouts': str(s.timeouts), 'protocol_errors': str(s.protocol_errors),
                'crc_errors': str(s.crc_errors + st.device_crc_errors),
                'stale_bytes': str(s.stale_bytes), 'disconnects': str(s.disconnects),
                'reconnects': str(s.reconnects), 'last_error': st.last_error,
            })
        status_msg.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        array = DiagnosticArray()
        array.header.stamp = self.get_clock().now().to_msg()
        array.status = [status_msg]
        self._diag_pub.publish(array)

    def _state_label(self) -> str:
        try:
            return str(self._state_machine.current_state[1])
        except (AttributeError, IndexError, TypeError):
            return 'unknown'

    def destroy_node(self) -> None:
        """Hold and close the port, then destroy the node."""
        if self.link is not None:
            self.link.stop()
            self.link = None
        super().destroy_node()


def _autostarted() -> BridgeNode:
    """Build the node and, with ``autostart``, configure and activate it."""
    node = BridgeNode()
    if (node.get_parameter('autostart').value
            and node.trigger_configure() == TransitionCallbackReturn.SUCCESS):
        node.trigger_activate()
    return node


def main(args: list[str] | None = None) -> int:
    """
    Run the bridge node (``servo_bridge_node --ros-args -p robot:=ID -p port:=PATH``).

    :func:`gait_common.ros.spin_node` runs it, so a SIGTERM that shuts the context down
    between two waits ends the spin cleanly (rclpy 7.1.6 raises RCLError there, not
    ExternalShutdownException); ``destroy_node`` then holds and closes the port.
    """
    spin_node(_autostarted, args)
    return 0


if __name__ == '__main__':
    sys.exit(main())
