"""
Fixtures of the bridge system tests: a probe node that talks to ``servo_bridge_node``.

The probe publishes ``/joint_commands``, records ``/joint_states`` and ``/diagnostics``, and
calls the bridge's services (lifecycle, parameters, estop), spinning in its own thread on the
test's fresh rclpy context.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
import threading
import time
from typing import Any

import pytest


class BridgeProbe:
    """A test-side node: commands out, joint states and diagnostics in, service calls."""

    def __init__(self, context: Any) -> None:
        """Create the node and start spinning it."""
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from sensor_msgs.msg import JointState

        self.node = Node('bridge_probe', context=context)
        self._JointState = JointState
        self.commands = self.node.create_publisher(JointState, '/joint_commands', 10)
        self.states: list[tuple[float, Any]] = []
        self.diagnostics: list[tuple[float, Any, float]] = []  # (received, status, stamp)
        self.lock = threading.Lock()
        self.node.create_subscription(JointState, '/joint_states', self._on_state, 50)
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag, 50)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _spin(self) -> None:
        while self._running:
            try:
                self.executor.spin_once(timeout_sec=0.02)
            except Exception:  # the context is shut down under us at teardown
                return

    def _on_state(self, msg: Any) -> None:
        with self.lock:
            self.states.append((time.monotonic(), msg))

    def _on_diag(self, msg: Any) -> None:
        stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        for status in msg.status:
            if status.name.startswith('servo_bridge'):
                with self.lock:
                    self.diagnostics.append((time.monotonic(), status, stamp))

    def close(self) -> None:
        """Stop spinning and destroy the node."""
        self._running = False
        self._thread.join(2.0)
        self.executor.shutdown()
        self.node.destroy_node()

    # --- helpers -------------------------------------------------------------------------
    def send(self, positions: Sequence[float], names: Sequence[str] = ('joint1', 'joint2'),
             velocities: Sequence[float] = ()) -> None:
        """Publish one joint command."""
        msg = self._JointState()
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.name = list(names)
        msg.position = [float(p) for p in positions]
        msg.velocity = [float(v) for v in velocities]
        self.commands.publish(msg)

    def stream(self, seconds: float, fn: Callable[[float], Sequence[float]],
               rate: float = 50.0) -> float:
        """Publish ``fn(t)`` at ``rate`` for ``seconds``; return the time of the last one."""
        start = time.monotonic()
        last = start
        while (t := time.monotonic() - start) < seconds:
            self.send(fn(t))
            last = time.monotonic()
            time.sleep(1.0 / rate)
        return last

    def last_diag(self) -> dict[str, str]:
        """Return the last bridge diagnostic as a dict (plus ``level`` and ``message``)."""
        with self.lock:
            if not self.diagnostics:
                return {}
            status = self.diagnostics[-1][1]
        values = {kv.key: kv.value for kv in status.values}
        values['level'] = str(int.from_bytes(status.level, 'little')
                              if isinstance(status.level, bytes) else int(status.level))
        values['message'] = status.message
        return values

    def diag_stamp(self, key: str, value: str, after: float = 0.0) -> float | None:
        """Return the bridge's stamp (s) of its first diagnostic with ``key == value``."""
        with self.lock:
            for _, status, stamp in self.diagnostics:
                if stamp > after and any(kv.key == key and kv.value == value
                                         for kv in status.values):
                    return stamp
        return None

    def states_stamped_between(self, start: float, end: float) -> list[Any]:
        """Return the /joint_states stamped (by the bridge's clock) in [start, end]."""
        with self.lock:
            return [m for _, m in self.states
                    if start <= m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec <= end]

    def last_state(self) -> Any:
        """Return the last /joint_states message (or None)."""
        with self.lock:
            return self.states[-1][1] if self.states else None

    def call(self, srv_type: Any, name: str, request: Any, timeout: float = 10.0) -> Any:
        """Call a service and wait for the response."""
        client = self.node.create_client(srv_type, name)
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                raise AssertionError(f'service {name} not available')
            future = client.call_async(request)
            deadline = time.monotonic() + timeout
            while not future.done():
                if time.monotonic() > deadline:
                    raise AssertionError(f'service {name} did not answer')
                time.sleep(0.01)
            return future.result()
        finally:
            self.node.destroy_client(client)

    def lifecycle_state(self) -> str:
        """Return the bridge's lifecycle state label."""
        from lifecycle_msgs.srv import GetState

        response = self.call(GetState, '/servo_bridge/get_state', GetState.Request())
        return response.current_state.label

    def change_state(self, transition: int) -> bool:
        """Trigger a lifecycle transition; return its success."""
        from lifecycle_msgs.msg import Transition
        from lifecycle_msgs.srv import ChangeState

        request = ChangeState.Request()
        request.transition = Transition(id=transition)
        return bool(self.call(ChangeState, '/servo_bridge/change_state', request).success)

    def set_parameter(self, name: str, value: str) -> bool:
        """Set a string parameter of the bridge; return success."""
        from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
        from rcl_interfaces.srv import SetParameters

        request = SetParameters.Request()
        request.parameters = [Parameter(name=name, value=ParameterValue(
            type=ParameterType.PARAMETER_STRING, string_value=value))]
        result = self.call(SetParameters, '/servo_bridge/set_parameters', request)
        return all(r.successful for r in result.results)


@pytest.fixture
def probe(rclpy_context: Any) -> Iterator[BridgeProbe]:
    """Yield a spinning :class:`BridgeProbe` on the test's ROS domain."""
    p = BridgeProbe(rclpy_context)
    try:
        yield p
    finally:
        p.close()
