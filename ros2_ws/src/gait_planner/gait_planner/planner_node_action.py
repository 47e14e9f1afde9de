"""
The planner's ExecuteGait action server (``~/execute_gait``), used by the planner node.

A goal is planned like a PlanGait request, published on ``~/joint_trajectory`` with a start
stamp slightly in the future and a trajectory id (``header.frame_id``), then followed through
the executor's ``~/state`` until it completes. Feedback (about 5 Hz and at every cycle
boundary) carries the cycle, the progress and the predicted and measured fiber pose (measured
from ``/odom`` relative to the pose at the start, when odometry arrives). Cancel calls the
executor's ``~/stop``: the robot holds where it is. One goal runs at a time and the newest
wins, as with joint_trajectory_controller: a new goal preempts the running one, which stops
the executor (the robot holds, as on cancel) and ends aborted, "preempted"; the new goal is
then planned from the held joints.
"""

from __future__ import annotations

import bisect
import math
import threading
import time
from typing import Any

from gait_interfaces.action import ExecuteGait
from gait_interfaces.msg import ExecutorState
from gait_planner import planning
from gait_mechanics.lie import group_by_name
from gait_planner.planner_node_msgs import request_from_msg, trajectory_msg
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rcl_interfaces.msg import ParameterDescriptor
from std_srvs.srv import Trigger

__all__ = ['ExecuteGaitServer', 'OdomHistory']

#: Seconds between publishing the trajectory and its start stamp (the executor gets it first).
START_LEAD = 0.2
#: Seconds to wait for a first /joint_states message before refusing a goal.
JOINT_STATE_TIMEOUT = 10.0
#: Seconds to wait for the executor to take the trajectory.
ACCEPT_TIMEOUT = 5.0
#: Seconds a new goal waits for the goal it preempts to stop the executor and end.
PREEMPT_TIMEOUT = 10.0


class OdomHistory:
    """Stamped fiber poses from /odom, angles unwrapped, interpolated at any stamp."""

    def __init__(self, maxlen: int = 20000) -> None:
        self._lock = threading.Lock()
        self._t: list[float] = []
        self._g: list[np.ndarray] = []
        self._maxlen = maxlen
        self.group = None

    def add(self, stamp: float, msg: Odometry) -> None:
        """Append one odometry message (needs :attr:`group` set)."""
        group = self.group
        if group is None:
            return
        p, o = msg.pose.pose.position, msg.pose.pose.orientation
        x, y, z, w = o.x, o.y, o.z, o.w
        if group.name == 'SO(3)':
            R = np.array([
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
            coords = np.asarray(group.coords(R), float)
        else:
            yaw = 2.0 * math.atan2(z, w)
            coords = np.array([p.x, p.y, yaw]) if group.name == 'SE(2)' else np.array([yaw])
        with self._lock:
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


class ExecuteGaitServer:
    """ExecuteGait for a :class:`gait_planner.planner_node.PlannerNode`."""

    def __init__(self, node: Any, *, callback_group: Any) -> None:
        self.node = node
        node.declare_parameter('executor', '/gait_executor', ParameterDescriptor(
            description='Name of the executor node (its ~/state and ~/stop).', read_only=True))
        executor = str(node.get_parameter('executor').value)
        self._busy = threading.Lock()
        self._count = 0
        self._newest = 0  # serial number of the newest goal: an older running one yields
        self._newest_lock = threading.Lock()
        self._state: ExecutorState | None = None
        self._state_lock = threading.Lock()
        self.odom = OdomHistory()
        node.create_subscription(ExecutorState, f'{executor}/state', self._state_callback, 10,
                                 callback_group=callback_group)
        node.create_subscription(Odometry, '/odom', self._odom_callback, 50,
                                 callback_group=callback_group)
        self.stop_client = node.create_client(Trigger, f'{executor}/stop',
                                              callback_group=callback_group)
        self.server = ActionServer(
            node, ExecuteGait, '~/execute_gait', execute_callback=self.execute_callback,
            goal_callback=self.goal_callback, cancel_callback=lambda _: CancelResponse.ACCEPT,
            callback_group=callback_group)

    # --- inputs -------------------------------------------------------------------------
    def _state_callback(self, msg: ExecutorState) -> None:
        with self._state_lock:
            self._state = msg

    def _odom_callback(self, msg: Odometry) -> None:
        self.odom.add(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, msg)

    def state(self) -> ExecutorState | None:
        """Return the latest executor state."""
        with self._state_lock:
            return self._state

    def _now(self) -> float:
        return self.node.get_clock().now().nanoseconds * 1e-9

    # --- the action ---------------------------------------------------------------------
    def goal_callback(self, goal: ExecuteGait.Goal) -> GoalResponse:
        """Accept every goal; a running one is preempted when the new one executes."""
        if self._busy.locked():
            self.node.get_logger().info('execute_gait: a new goal preempts the running one')
        return GoalResponse.ACCEPT

    def _fail(self, handle: Any, message: str, plan: Any = None) -> ExecuteGait.Result:
        handle.abort()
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
        with self._newest_lock:
            self._newest += 1
            serial = self._newest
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
            if serial != self._newest:
                return self._preempted(handle, None, 'before it started')
            return self._execute(handle, serial)
        except Exception as exc:  # the node must keep serving: report it
            return self._fail(handle, f'internal error: {exc!r}')
        finally:
            self._busy.release()

    def _preempted(self, handle: Any, plan: Any, where: str) -> ExecuteGait.Result:
        """Abort a goal a newer one replaces; a started one first stops the executor."""
        message = f'preempted by a newer goal {where}'
        if plan is not None:
            message += f'; the executor holds: {self._stop_executor()}'
        return self._fail(handle, message, plan)

    def _execute(self, handle: Any, serial: int) -> ExecuteGait.Result:
        if not self.node.current_joints():
            self.node.make_plan_wait_joints(JOINT_STATE_TIMEOUT)
        if not self.node.current_joints():
            return self._fail(handle, f'no /joint_states within {JOINT_STATE_TIMEOUT:g} s: '
                              'is the bridge running? (the approach starts at the measured '
                              'joints)')
        try:
            plan = self.node.make_plan(request_from_msg(handle.request))
        except planning.PlanError as exc:
            return self._fail(handle, str(exc))
        group = group_by_name(plan.group)
        self.odom.group = group
        self._count += 1
        trajectory_id = f'gait_planner-{self._count}-{plan.gait}'
        traj = trajectory_msg(plan)
        start = self._now() + START_LEAD
        ns = round(start * 1e9)
        traj.header.stamp.sec, traj.header.stamp.nanosec = ns // 10 ** 9, ns % 10 ** 9
        traj.header.frame_id = trajectory_id
        before = self.state()
        rejected_before = before.rejected if before is not None else 0
        self.node.publish_plan(plan, traj)
        self.node.get_logger().info(f'execute_gait {trajectory_id}: {plan.message}')
        # The executor takes it (or says why not).
        deadline = time.monotonic() + ACCEPT_TIMEOUT
        while True:
            state = self.state()
            if state is not None and state.trajectory_id == trajectory_id:
                break
            if state is not None and state.rejected > rejected_before:
                return self._fail(handle, f'the executor {state.message}', plan)
            if time.monotonic() > deadline:
                return self._fail(handle, 'the executor did not take the trajectory within '
                                  f'{ACCEPT_TIMEOUT:g} s (is the executor running?)', plan)
            if handle.is_cancel_requested or serial != self._newest:
                break
            time.sleep(0.02)
        end = start + plan.duration
        coords = list(plan.fiber_coordinates)
        last_cycle = 0
        next_feedback = 0.0
        while True:
            now = self._now()
            if handle.is_cancel_requested:
                held = self._stop_executor()
                handle.canceled()
                return ExecuteGait.Result(
                    success=False, message=f'canceled at t = {max(0.0, now - start):.3f} s; '
                    f'the executor holds: {held}', fiber_coordinates=coords,
                    predicted_net_displacement=list(plan.net_displacement),
                    measured_net_displacement=self._measured(group, start, now) or [])
            if serial != self._newest:
                return self._preempted(handle, plan, f'at t = {max(0.0, now - start):.3f} s')
            state = self.state()
            elapsed = now - start
            cycle = min(plan.cycles, max(1, math.floor(
                (elapsed - plan.approach_duration) / plan.period) + 1))
            if now >= next_feedback or cycle != last_cycle:
                self._feedback(handle, plan, group, start, now, cycle)
                next_feedback = now + 0.2
                last_cycle = cycle
            done = state is not None and state.trajectory_id == trajectory_id and \
                state.mode in (ExecutorState.MODE_IDLE,) and state.progress >= 1.0
            if state is not None and state.trajectory_id != trajectory_id:
                return self._fail(handle, f'the trajectory was replaced by '
                                  f'{state.trajectory_id!r}', plan)
            if state is not None and state.trajectory_id == trajectory_id and \
                    state.mode == ExecutorState.MODE_HOLDING:
                return self._fail(handle, 'the executor was stopped', plan)
            if done and now >= end:
                break
            if now > end + 10.0 + plan.duration:
                return self._fail(handle, 'the executor did not finish the trajectory', plan)
            time.sleep(0.02)
        # Wait (briefly) for odometry covering the end of the trajectory.
        wait_until = time.monotonic() + 1.0
        while self.odom.latest_stamp() < end and time.monotonic() < wait_until:
            time.sleep(0.02)
        measured = self._measured(group, start, end)
        self._feedback(handle, plan, group, start, end, plan.cycles, progress=1.0)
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

    def _feedback(self, handle: Any, plan: Any, group: Any, start: float, now: float,
                  cycle: int, progress: float | None = None) -> None:
        # Compare at the newest odometry stamp (odometry trails the clock by a few ms).
        latest = self.odom.latest_stamp()
        measured = self._measured(group, start, now) if latest >= start else None
        at = min(now, latest) if measured is not None else now
        elapsed = min(max(0.0, at - start), plan.duration)
        predicted = [float(np.interp(elapsed, plan.path_times, plan.path_poses[:, i]))
                     for i in range(plan.path_poses.shape[1])]
        handle.publish_feedback(ExecuteGait.Feedback(
            cycle=int(cycle),
            progress=float(progress if progress is not None else elapsed / plan.duration),
            fiber_coordinates=list(plan.fiber_coordinates), predicted_pose=predicted,
            measured_pose=measured or [], measured_available=measured is not None))
