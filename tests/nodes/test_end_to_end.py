"""
End to end over DDS: ``gaitctl up ROBOT --mock`` in its own process group, ExecuteGait from
the test, and the test's own measurements of /joint_states and /odom.

References: the published JointTrajectory itself (for the joint tracking), and the planner's
predicted net displacement, compared with the test's own relative pose from /odom at the
trajectory's start and end stamps (within 2 % with zero actuator lag).
"""

from itertools import pairwise
import json
import math
import queue
import shutil
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

# Timing-sensitive: these run one at a time on one worker (see conftest.py).
pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.xdist_group('realtime')]


def _sec(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


class Probe:
    """A node recording /odom, /joint_states and the latched trajectory; an action client."""

    def __init__(self, context, name='e2e_probe'):
        import rclpy
        from gait_interfaces.action import ExecuteGait
        from gait_interfaces.msg import ExecutorState, GaitRequest
        from nav_msgs.msg import Odometry
        from rclpy.action import ActionClient
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState
        from trajectory_msgs.msg import JointTrajectory

        self.node = rclpy.create_node(name, context=context)
        self.odom, self.joints, self.trajectories, self.states = [], [], [], []
        self.commands = []
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.node.create_subscription(Odometry, '/odom', self.odom.append, 200)
        self.node.create_subscription(JointState, '/joint_states', self.joints.append, 200)
        self.node.create_subscription(JointState, '/joint_commands', self.commands.append, 200)
        self.node.create_subscription(JointTrajectory, '/gait_planner/joint_trajectory',
                                      self.trajectories.append, latched)
        self.node.create_subscription(ExecutorState, '/gait_executor/state',
                                      self.states.append, 10)
        self.client = ActionClient(self.node, ExecuteGait, '/gait_planner/execute_gait')
        # An ExecuteGait goal of GaitRequest fields.
        self.goal_type = lambda **fields: ExecuteGait.Goal(request=GaitRequest(**fields))
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self._calls: queue.Queue = queue.Queue()
        self._done = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        while not self._done.is_set():
            while True:
                try:
                    fn, box, ready = self._calls.get_nowait()
                except queue.Empty:
                    break
                try:
                    box.append((fn(), None))
                except Exception as exc:  # handed back to the caller
                    box.append((None, exc))
                ready.set()
            self.executor.spin_once(timeout_sec=0.01)

    def on_spin_thread(self, fn):
        """
        Return ``fn()`` run on the spinning thread.

        rclpy 7.1.6's ActionClient.*_async race the executor when called from another thread
        (ros2/rclpy#1123): a response taken before the request is registered is dropped, and
        the future never completes.
        """
        box, ready = [], threading.Event()
        self._calls.put((fn, box, ready))
        assert ready.wait(10.0), 'the probe thread did not run the call'
        value, exc = box[0]
        if exc is not None:
            raise exc
        return value

    def close(self):
        self._done.set()
        self.thread.join(5.0)
        self.executor.shutdown()
        self.node.destroy_node()

    def send(self, wait_until, **fields):
        assert self.client.wait_for_server(timeout_sec=30.0), 'no execute_gait server'
        # As a user would: the suite is up once the bridge publishes the joints.
        wait_until(lambda: self.joints, 30, what='/joint_states from the mock bridge')
        goal = self.goal_type(**fields)
        future = self.on_spin_thread(lambda: self.client.send_goal_async(goal))
        wait_until(future.done, 20, what='goal response')
        handle = future.result()
        assert handle.accepted
        return handle

    def result(self, handle, wait_until, timeout):
        future = self.on_spin_thread(handle.get_result_async)
        wait_until(future.done, timeout, what='action result')
        return future.result().result

    # --- measurements ---------------------------------------------------------------
    def poses(self, group):
        """Return stamps (N,) and fiber poses (N, l) from /odom, angles unwrapped."""
        odom = list(self.odom)  # a snapshot: the spinning thread appends
        t = np.array([_sec(m.header.stamp) for m in odom])
        yaw = np.unwrap([2 * math.atan2(m.pose.pose.orientation.z, m.pose.pose.orientation.w)
                         for m in odom])
        if group == 'SE(2)':
            g = np.column_stack([[m.pose.pose.position.x for m in odom],
                                 [m.pose.pose.position.y for m in odom], yaw])
        else:
            g = yaw[:, None]
        order = np.argsort(t)
        return t[order], g[order]

    def relative(self, group, t0, t1):
        """Return the pose at t1 relative to the pose at t0 (SE(2) or SO(2))."""
        t, g = self.poses(group)
        assert t[0] <= t0 and t[-1] >= t1, 'odometry does not cover the trajectory'
        a = np.array([np.interp(t0, t, g[:, i]) for i in range(g.shape[1])])
        b = np.array([np.interp(t1, t, g[:, i]) for i in range(g.shape[1])])
        if group == 'SE(2)':
            c, s = math.cos(a[2]), math.sin(a[2])
            dx, dy = b[0] - a[0], b[1] - a[1]
            return np.array([c * dx + s * dy, -s * dx + c * dy, b[2] - a[2]])
        return b - a


def _up(spawn, robot):
    exe = shutil.which('gaitctl')
    assert exe, 'gaitctl is not on PATH (run the tests with scripts/env)'
    return spawn([exe, 'up', robot, '--mock'])


def _trajectory_table(traj):
    t = np.array([_sec(p.time_from_start) for p in traj.points])
    q = np.array([list(p.positions) for p in traj.points])
    return _sec(traj.header.stamp), t, q


def _execute(probe, wait_until, robot, gait, *, period, odom_after):
    """
    Execute 2 cycles of ``gait`` by the action and wait for odometry past the end.

    :returns: the action result, the published trajectory, its start and end stamps (s).
    """
    handle = probe.send(wait_until, robot=robot, gait=gait, cycles=2, period=period)
    result = probe.result(handle, wait_until, 40)
    assert result.success, result.message
    traj = probe.trajectories[-1]
    t0, t, _ = _trajectory_table(traj)
    end = t0 + t[-1]
    wait_until(lambda: probe.odom and _sec(probe.odom[-1].header.stamp) > end + odom_after,
               10, what=f'odometry {odom_after:g} s after the end')
    return result, traj, t0, end


def _check_tracking(probe, traj, tol):
    """
    Assert that /joint_states follows the trajectory within ``tol`` where it was commanded.

    A joint state stamped inside a gap of over 0.1 s between the executor's stamped
    /joint_commands (the executor process stalled on a loaded machine, so the mock held the
    joints as the robot would) measures the executor's timing, not the tracking: it is left
    out, and such gaps may cover at most a fifth of the trajectory. The executor's rate itself
    is measured in benchmarks/bench_nodes.py.
    """
    t0, t, q = _trajectory_table(traj)
    names = list(traj.joint_names)
    cmd = np.sort([_sec(c.header.stamp) - t0 for c in list(probe.commands)])
    cmd = cmd[(cmd >= t[0] - 0.1) & (cmd <= t[-1] + 0.1)]
    assert cmd.size > 10 * (t[-1] - t[0]), 'too few /joint_commands'
    gaps = [(a, b) for a, b in pairwise(cmd) if b - a > 0.1]
    errors, stamps = [], []
    for js in list(probe.joints):
        stamp = _sec(js.header.stamp) - t0
        if t[0] <= stamp <= t[-1] and not any(a < stamp < b for a, b in gaps):
            pos = dict(zip(js.name, js.position, strict=True))
            errors.append(max(abs(pos[n] - np.interp(stamp, t, q[:, j]))
                              for j, n in enumerate(names)))
            stamps.append(stamp)
    assert sum(b - a for a, b in gaps) < 0.2 * (t[-1] - t[0]), \
        f'the executor stalled too long: command gaps {gaps}'
    # The samples must cover the trajectory densely enough to see the tracking: at least 10
    # per second, no hole over 1 s besides the command gaps.
    edges = np.concatenate([[t[0]], np.sort(stamps), [t[-1]]])
    holes = np.diff(edges) - [sum(max(0.0, min(b, hi) - max(a, lo)) for a, b in gaps)
                              for lo, hi in pairwise(edges)]
    assert len(errors) > 8 * (t[-1] - t[0]), 'too few /joint_states samples'
    assert np.max(holes) < 1.0, 'a hole in the /joint_states samples'
    assert max(errors) < tol, f'tracking error {max(errors):.4f} (gaps {gaps})'
    return max(errors)


def test_vi_snakeboard_executes_tracks_matches_prediction_coasts_preempts_and_cancel_holds(
        spawn, ros_domain_id, rclpy_context, wait_until):
    from gait_interfaces.msg import ExecutorState

    suite = _up(spawn, 'sim_vi_snakeboard')
    probe = Probe(rclpy_context)
    try:
        result, traj, t0, end = _execute(probe, wait_until, 'sim_vi_snakeboard', 'KD_phi1',
                                         period=2.0, odom_after=1.0)
        # /joint_states follows the published trajectory (zero lag: interpolation error).
        _check_tracking(probe, traj, tol=0.01)
        # /odom net displacement (the test's own) vs the planner's prediction: within 2 %.
        measured = probe.relative('SE(2)', t0, end)
        predicted = np.array(result.predicted_net_displacement)
        assert np.linalg.norm(measured - predicted) <= 0.02 * np.linalg.norm(predicted)
        # After the joints stop, the mixed system coasts on its momentum.
        after = probe.relative('SE(2)', end + 0.1, end + 1.0)
        still = [js for js in probe.joints if _sec(js.header.stamp) > end + 0.1]
        assert still and all(max(abs(v) for v in js.velocity) < 1e-9 for js in still)
        assert np.linalg.norm(after) > 1e-3
        # A new goal preempts the running one (the newest wins, as with
        # joint_trajectory_controller): here ``gaitctl execute`` preempts the probe's goal.
        seen = _ids(probe)
        first = probe.send(wait_until, robot='sim_vi_snakeboard', gait='KD_phi2', cycles=3,
                           period=2.0)
        first_id = _wait_running(probe, wait_until, seen, 'the first goal running')
        client = spawn([shutil.which('gaitctl'), 'execute', 'sim_vi_snakeboard', 'KD_phi1',
                        '--cycles', '3', '--period', '2.0'])
        preempted = probe.result(first, wait_until, 20)
        assert not preempted.success and 'preempted by a newer goal' in preempted.message
        # The first goal's follow goal was canceled (the robot held) before the new one ran.
        assert 'the executor holds: holding' in preempted.message, preempted.message
        second_id = _wait_running(probe, wait_until, seen | {first_id},
                                  'the preempting goal running')
        assert second_id != first_id
        # Cancel it the way a user does, Ctrl-C in ``gaitctl execute``: the goal is canceled
        # and the executor holds the commanded position.
        time.sleep(1.0)
        client.signal(signal.SIGINT)
        wait_until(lambda: not client.alive(), 20, what='gaitctl execute to end on Ctrl-C')
        assert client.popen.returncode == 1, client.output()
        assert 'canceling (the robot holds)' in client.output()
        assert 'canceled' in client.output().split('canceling')[-1], client.output()
        wait_until(lambda: probe.states[-1].mode == ExecutorState.MODE_HOLDING, 5,
                   what='holding')
        time.sleep(0.3)
        n = len(probe.joints)
        # Holding: the joints keep being reported, all at the same position (a window long
        # enough to ride out a stalled process on a loaded machine).
        wait_until(lambda: len(probe.joints) - n > 20, 10, what='joint states while holding')
        held = probe.joints[n:]
        assert len(held) > 20
        first = np.array(held[0].position)
        for js in held:
            assert np.array(js.position) == pytest.approx(first, abs=1e-9)
            assert max(abs(v) for v in js.velocity) == 0.0
        assert suite.alive()
    finally:
        probe.close()
    # gaitctl up itself gives its nodes SIGINT 5 s, then SIGTERM 3 s: wait for all of it.
    suite.stop(timeout=20.0)
    assert suite.popen.returncode == 0, suite.output()
    assert 'gaitctl up: stopped.' in suite.output()


def test_lego_pivoting_snake_with_the_mock_matches_prediction(spawn, ros_domain_id,
                                                              rclpy_context, wait_until):
    suite = _up(spawn, 'lego_pivoting_snake')
    probe = Probe(rclpy_context)
    try:
        result, traj, t0, end = _execute(probe, wait_until, 'lego_pivoting_snake', 'phi1',
                                         period=3.0, odom_after=0.0)
        _check_tracking(probe, traj, tol=0.01)
        measured = probe.relative('SO(2)', t0, end)
        predicted = np.array(result.predicted_net_displacement)
        assert abs(measured[0] - predicted[0]) <= 0.02 * abs(predicted[0])
        # The planner's own measurement agrees with the test's.
        assert result.measured_net_displacement[0] == pytest.approx(measured[0], abs=2e-3)
    finally:
        probe.close()
    # gaitctl up itself gives its nodes SIGINT 5 s, then SIGTERM 3 s: wait for all of it.
    suite.stop(timeout=20.0)
    assert suite.popen.returncode == 0, suite.output()


def test_vi_snakeboard_second_goal_is_predicted_from_the_momentum_the_first_left(
        spawn, ros_domain_id, rclpy_context, wait_until):
    """
    A mixed system glides on after a gait (no friction): the next goal starts moving.

    Reference: the test's own /odom relative pose over the second trajectory; a prediction
    from rest misses it by about 80 % here.
    """
    suite = _up(spawn, 'sim_vi_snakeboard')
    probe = Probe(rclpy_context)
    try:
        first, _, _, end = _execute(probe, wait_until, 'sim_vi_snakeboard', 'KD_phi3',
                                    period=2.0, odom_after=0.6)
        # The joints rest after the first goal, the body does not, and the message says so.
        glide = probe.relative('SE(2)', end + 0.1, end + 0.6)
        assert np.linalg.norm(glide[:2]) > 0.05, glide
        # The /odom twist the planner reads is the body velocity xi in the body frame: while
        # gliding xi is constant, so the relative pose over h is exp(h xi), solved here.
        gliding = [m for m in list(probe.odom) if end + 0.1 < _sec(m.header.stamp) < end + 0.6]
        ta, tb = _sec(gliding[0].header.stamp), _sec(gliding[-1].header.stamp)
        dx, dy, dth = probe.relative('SE(2)', ta, tb)
        c, s = math.cos(dth), math.sin(dth)
        v_mat = np.array([[s, c - 1.0], [1.0 - c, s]]) / dth  # exp's V(dth), dth = w h
        xi = np.append(np.linalg.solve(v_mat, [dx, dy]), dth) / (tb - ta)
        for m in (gliding[0], gliding[-1]):
            tw = m.twist.twist
            assert [tw.linear.x, tw.linear.y, tw.angular.z] == pytest.approx(xi, abs=1e-4)
        assert 'keeps gliding' in first.message and 'to rest;' not in first.message, \
            first.message
        second, _, t0, end = _execute(probe, wait_until, 'sim_vi_snakeboard', 'PK_phi1',
                                      period=2.0, odom_after=0.0)
        assert 'initial momentum rho = ' in second.message, second.message
        measured = probe.relative('SE(2)', t0, end)
        predicted = np.array(second.predicted_net_displacement)
        assert np.linalg.norm(measured - predicted) <= 0.02 * np.linalg.norm(predicted), \
            (measured, predicted, second.message)
        # The planner's own measurement covers the same interval (the body is moving at
        # both ends of it).
        assert second.measured_net_displacement == pytest.approx(measured, abs=2e-3)
    finally:
        probe.close()
    suite.stop(timeout=20.0)
    assert suite.popen.returncode == 0, suite.output()


def _stamp_ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def _burst(probes, wait_until, gaits):
    """
    Send one ExecuteGait goal (1 cycle) per gait, back to back, round-robin over ``probes``.

    One probe sends its goals in one go on its spinning thread (no wait between them); several
    probes send at the same time, each from its own thread. Returns ``(probe, label, handle)``
    per goal (label ``GAIT#k``, k = the index in ``gaits``), each probe's in sending order, and
    the feedback received per label.
    """
    labels = [f'{gait}#{k}' for k, gait in enumerate(gaits)]
    mine = {id(p): [lb for k, lb in enumerate(labels) if probes[k % len(probes)] is p]
            for p in probes}
    feedbacks, futures = {}, {}

    def send_all(probe):
        def fire():
            return [probe.client.send_goal_async(
                probe.goal_type(robot='sim_vi_snakeboard', gait=label.split('#')[0],
                                cycles=1, period=2.0),
                feedback_callback=lambda msg, lb=label: feedbacks.setdefault(lb, []).append(msg))
                for label in mine[id(probe)]]
        futures[id(probe)] = probe.on_spin_thread(fire)

    for probe in probes:
        assert probe.client.wait_for_server(timeout_sec=30.0), 'no execute_gait server'
    wait_until(lambda: probes[0].joints, 30, what='/joint_states from the mock bridge')
    threads = [threading.Thread(target=send_all, args=(p,)) for p in probes]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(15.0)
    goals = []
    for probe in probes:
        for label, future in zip(mine[id(probe)], futures[id(probe)], strict=True):
            wait_until(future.done, 20, what=f'the goal response for {label}')
            assert future.result().accepted, label
            goals.append((probe, label, future.result()))
    return goals, feedbacks


def _check_newest_wins(goals, feedbacks, wait_until):
    """
    Assert that only the goal accepted last runs (the test then cancels it).

    Every other goal of the burst ends aborted, preempted by a newer goal.
    """
    from action_msgs.msg import GoalStatus

    newest = max(goals, key=lambda g: _stamp_ns(g[2].stamp))
    probe, label, handle = newest
    wait_until(lambda: feedbacks.get(label), 40, what=f'feedback of the newest goal {label}')
    cancel = probe.on_spin_thread(handle.cancel_goal_async)
    wait_until(cancel.done, 20, what='the cancel response')
    outcomes = {}
    for probe, lb, goal in goals:
        future = probe.on_spin_thread(goal.get_result_async)
        wait_until(future.done, 40, what=f'the result of {lb}')
        outcomes[lb] = (future.result().status, future.result().result.message)
    for _, lb, goal in goals:
        status, message = outcomes[lb]
        if goal is handle:
            assert status == GoalStatus.STATUS_CANCELED, (lb, outcomes)
            assert message.startswith('canceled'), (lb, outcomes)
        else:
            assert status == GoalStatus.STATUS_ABORTED, (lb, outcomes)
            assert 'preempted by a newer goal' in message, (lb, outcomes)


def test_goal_bursts_of_2_to_5_from_one_client_and_from_several_the_newest_wins(
        spawn, ros_domain_id, rclpy_context, wait_until):
    """
    Bursts of goals sent with no wait between them: only the goal accepted last runs.

    From one client that is the last one sent (its goals arrive, and are accepted, in sending
    order); from several clients (each its own DDS participant) it is the goal with the latest
    acceptance stamp. Three rounds of bursts of 2 to 5 goals from one client, then bursts of 2
    to 5 goals spread over three clients.
    """
    import rclpy
    from rclpy.context import Context

    suite = _up(spawn, 'sim_vi_snakeboard')
    probe = Probe(rclpy_context)
    contexts = []
    others = []
    try:
        for _ in range(3):
            for n in (2, 3, 4, 5):
                goals, feedbacks = _burst([probe], wait_until,
                                          [f'KD_phi{1 + k % 3}' for k in range(n)])
                stamps = [_stamp_ns(h.stamp) for _, _, h in goals]
                assert stamps == sorted(stamps), f'burst of {n}: accepted out of sending order'
                _check_newest_wins(goals, feedbacks, wait_until)
        for k in range(2):
            context = Context()
            rclpy.init(context=context, domain_id=ros_domain_id)
            contexts.append(context)
            others.append(Probe(context, name=f'e2e_probe_{k + 1}'))
        for n in (2, 3, 4, 5):
            goals, feedbacks = _burst([probe, *others], wait_until,
                                      [f'KD_phi{1 + k % 3}' for k in range(n)])
            _check_newest_wins(goals, feedbacks, wait_until)
        assert suite.alive()
    finally:
        for p in (probe, *others):
            p.close()
        for context in contexts:
            rclpy.shutdown(context=context)
    suite.stop(timeout=20.0)


def _gaitctl(spawn, *args):
    exe = shutil.which('gaitctl')
    assert exe, 'gaitctl is not on PATH (run the tests with scripts/env)'
    return spawn([exe, *args])


def _ids(probe):
    """Return the trajectory ids (follow goal ids) the executor has run so far."""
    return {s.trajectory_id for s in list(probe.states)}


def _wait_running(probe, wait_until, seen, what):
    """Wait until the executor runs a trajectory whose id is not in ``seen``; return it."""
    from gait_interfaces.msg import ExecutorState

    wait_until(lambda: probe.states and probe.states[-1].mode == ExecutorState.MODE_RUNNING
               and probe.states[-1].trajectory_id not in seen, 40, what=what)
    return probe.states[-1].trajectory_id


def test_execute_ends_naming_the_node_when_the_executor_the_bridge_or_the_planner_dies(
        ros_process, spawn, rclpy_context, wait_until):
    """
    ``kill -9`` of a node during ``gaitctl execute --cycles 3``: the client ends, exit 1, and
    says which node is gone (the planner aborts the goal when the executor's feedback or
    ~/state or the bridge's /joint_states go silent; the client itself tells a dead planner by
    the silence of its feedback). One set of nodes, the dead one restarted between the cases;
    the executor at once, mid-gait: the restarted executor must not resume the old trajectory
    (it stays idle and holds; the old one, latched on a topic, used to come back).
    """
    from gait_interfaces.msg import ExecutorState

    robot = ('--ros-args', '-p', 'robot:=sim_vi_snakeboard')
    planner = ros_process('gait_planner', 'planner_node', *robot)
    executor = ros_process('gait_executor', 'executor_node', *robot)
    bridge = ros_process('servo_bridge', 'mock_bridge_node', *robot)
    probe = Probe(rclpy_context)
    try:
        assert probe.client.wait_for_server(timeout_sec=30.0), 'no execute_gait server'
        wait_until(lambda: probe.joints, 30, what='/joint_states from the mock bridge')

        def run_and_kill(gait, node, after_kill=None):
            seen = _ids(probe)
            client = _gaitctl(spawn, 'execute', 'sim_vi_snakeboard', gait, '--cycles', '3',
                              '--period', '2.0')
            _wait_running(probe, wait_until, seen, f'{gait} running')
            node.signal(signal.SIGKILL)
            if after_kill is not None:
                after_kill()
            wait_until(lambda: not client.alive(), 30, what='gaitctl execute to end')
            assert client.popen.returncode == 1, client.output()
            return client.output()

        # The executor dies and is restarted at once, mid-gait: the planner aborts the goal,
        # naming it (the new executor knows nothing of the goal: its feedback stays silent).
        restarted = []

        def restart():
            time.sleep(0.3)
            restarted.append(len(probe.states))
            ros_process('gait_executor', 'executor_node', *robot)

        out = run_and_kill('KD_phi1', executor, restart)
        assert 'the executor /gait_executor is gone' in out, out
        traj = probe.trajectories[-1]
        _, t, _ = _trajectory_table(traj)
        end = _sec(traj.header.stamp) + t[-1]
        assert time.time() < end, 'the goal ended after its trajectory: not a mid-gait restart'
        # The restarted executor never runs the old trajectory: idle (then holding, told so
        # by the aborting goal) past the old trajectory's end, its commands constant.
        n_commands = len(probe.commands)
        wait_until(lambda: time.time() > end + 1.0, 30, what="the old trajectory's end")
        after = probe.states[restarted[0]:]
        assert after and all(s.mode in (ExecutorState.MODE_IDLE, ExecutorState.MODE_HOLDING)
                             and not s.trajectory_id and s.rejected == 0 for s in after), \
            [(s.mode, s.trajectory_id, s.message) for s in after]
        held = probe.commands[n_commands:]
        assert len(held) > 50
        assert all(list(c.position) == list(held[0].position) for c in held)
        # The bridge dies: the goal aborts, naming it, and the executor holds.
        out = run_and_kill('KD_phi2', bridge)
        assert 'the bridge /mock_bridge is gone' in out, out
        wait_until(lambda: probe.states[-1].mode == ExecutorState.MODE_HOLDING, 10,
                   what='the executor holding')
        ros_process('servo_bridge', 'mock_bridge_node', *robot)
        n = len(probe.joints)
        wait_until(lambda: len(probe.joints) > n, 30, what='/joint_states again')
        # The planner dies: gaitctl execute notices the silence of the feedback.
        out = run_and_kill('KD_phi3', planner)
        assert 'the planner /gait_planner is gone' in out, out
    finally:
        probe.close()


def test_a_goal_paused_longer_than_its_trajectory_stays_alive_and_follows_the_executor(
        spawn, ros_domain_id, rclpy_context, wait_until):
    """
    The executor paused for longer than the trajectory plus 10 s (where the goal used to abort
    while the executor stayed paused), then resumed: the goal lives on and succeeds, and its
    feedback progress is the executor's, frozen while paused.
    """
    from gait_interfaces.msg import ExecutorState
    from std_srvs.srv import Trigger

    suite = _up(spawn, 'sim_vi_snakeboard')
    probe = Probe(rclpy_context)
    services = {name: probe.on_spin_thread(
        lambda name=name: probe.node.create_client(Trigger, f'/gait_executor/{name}'))
        for name in ('pause', 'resume')}

    def trigger(name):  # as gaitctl pause / resume do (their start-up is slower)
        assert services[name].wait_for_service(timeout_sec=20.0), name
        future = probe.on_spin_thread(lambda: services[name].call_async(Trigger.Request()))
        wait_until(future.done, 20, what=f'the answer of ~/{name}')
        return future.result()

    try:
        feedback = []
        assert probe.client.wait_for_server(timeout_sec=30.0), 'no execute_gait server'
        wait_until(lambda: probe.joints, 30, what='/joint_states from the mock bridge')
        goal = probe.goal_type(robot='sim_vi_snakeboard', gait='KD_phi1', cycles=1, period=1.0)
        sent = probe.on_spin_thread(lambda: probe.client.send_goal_async(
            goal, feedback_callback=lambda msg: feedback.append((time.monotonic(), msg))))
        wait_until(sent.done, 20, what='goal response')
        handle = sent.result()
        result = probe.on_spin_thread(handle.get_result_async)
        wait_until(lambda: probe.states and probe.states[-1].mode == ExecutorState.MODE_RUNNING
                   and probe.states[-1].progress > 0.1, 30, what='the trajectory under way')
        assert trigger('pause').success
        wait_until(lambda: probe.states[-1].mode == ExecutorState.MODE_PAUSED, 10,
                   what='the executor paused')
        paused_at = time.monotonic()
        traj = probe.trajectories[-1]
        _, t, _ = _trajectory_table(traj)
        # The old deadline: the trajectory's end plus 10 s plus its duration again.
        wait_until(lambda: time.time() > _sec(traj.header.stamp) + 2 * t[-1] + 11.0, 40,
                   what='the old deadline to pass')
        assert not result.done(), result.result().result.message
        assert probe.states[-1].mode == ExecutorState.MODE_PAUSED
        # While paused, the feedback reports the executor's (frozen) progress.
        frozen = [fb.feedback.progress for stamp, fb in feedback if stamp > paused_at + 1.0]
        assert len(frozen) > 10
        assert max(frozen) == min(frozen) < 1.0
        assert frozen[0] == pytest.approx(probe.states[-1].progress, abs=1e-9)
        assert trigger('resume').success
        wait_until(result.done, 30, what='the result after the resume')
        assert result.result().result.success, result.result().result.message
        assert feedback[-1][1].feedback.progress == 1.0
    finally:
        probe.close()
    suite.stop(timeout=20.0)


def test_execute_record_checks_the_recorder_before_the_goal(spawn, ros_domain_id,
                                                            rclpy_context, wait_until,
                                                            tmp_path):
    """
    ``gaitctl execute --record DIR``: a bag that cannot be created fails the command before
    any goal is sent (nothing moves); a good DIR records the execution.
    """
    from gait_experiments.bag import BagReader

    suite = _up(spawn, 'sim_vi_snakeboard')
    probe = Probe(rclpy_context)
    try:
        assert probe.client.wait_for_server(timeout_sec=30.0), 'no execute_gait server'
        wait_until(lambda: probe.joints, 30, what='/joint_states from the mock bridge')
        (tmp_path / 'a_file').write_text('not a directory')
        bad = _gaitctl(spawn, 'execute', 'sim_vi_snakeboard', 'KD_phi1', '--cycles', '1',
                       '--record', str(tmp_path / 'a_file' / 'bag'))
        wait_until(lambda: not bad.alive(), 40, what='gaitctl execute --record to fail')
        assert bad.popen.returncode == 1, bad.output()
        assert 'the recorder could not start' in bad.output(), bad.output()
        assert 'no goal was sent' in bad.output(), bad.output()
        time.sleep(1.0)  # a trajectory, had one been published, would have arrived by now
        assert not probe.trajectories, 'a goal was executed although recording failed'
        assert all(not s.trajectory_id for s in probe.states)
        # A good directory: the goal runs once the recorder records, and the bag has it.
        bag = tmp_path / 'bag'
        good = _gaitctl(spawn, 'execute', 'sim_vi_snakeboard', 'KD_phi1', '--cycles', '1',
                        '--period', '1.0', '--record', str(bag))
        wait_until(lambda: not good.alive(), 60, what='gaitctl execute --record')
        assert good.popen.returncode == 0, good.output()
        with BagReader(bag) as reader:
            counts = reader.message_counts()
        assert counts.get('/gait_planner/joint_trajectory') == 1, counts
        assert counts.get('/joint_commands', 0) > 100, counts
    finally:
        probe.close()
    suite.stop(timeout=20.0)


def test_execute_timeout_bounds_the_whole_execution(spawn, ros_domain_id, rclpy_context,
                                                    wait_until):
    """``gaitctl execute --timeout S``: past S seconds the goal is canceled, the robot holds."""
    from gait_interfaces.msg import ExecutorState

    suite = _up(spawn, 'sim_vi_snakeboard')
    probe = Probe(rclpy_context)
    try:
        assert probe.client.wait_for_server(timeout_sec=30.0), 'no execute_gait server'
        wait_until(lambda: probe.joints, 30, what='/joint_states from the mock bridge')
        # 3 cycles of 4 s: far longer than the 6 s allowed.
        client = _gaitctl(spawn, 'execute', 'sim_vi_snakeboard', 'KD_phi1', '--cycles', '3',
                          '--period', '4.0', '--timeout', '6')
        _wait_running(probe, wait_until, set(), 'the goal running')
        wait_until(lambda: not client.alive(), 30, what='gaitctl execute to give up')
        assert client.popen.returncode == 1, client.output()
        assert 'no result within --timeout 6 s' in client.output(), client.output()
        assert 'canceled at t =' in client.output(), client.output()
        assert probe.states[-1].mode == ExecutorState.MODE_HOLDING
    finally:
        probe.close()
    suite.stop(timeout=20.0)


# --- a user's system (issue 12) ---------------------------------------------------------
#: The gait: a travelling wave about the bent shape (1, 1, -1, -1), away from the singular
#: shapes (the straight snake has three parallel wheel axles).
GAITS = """\
system: wheeled_chain5
gaits:
  - name: wave
    description: travelling wave about the bent shape (1, 1, -1, -1)
    expressions: ['1 + 0.3*sin(t)', '1 + 0.3*sin(t - pi/3)', '-1 + 0.3*sin(t - 2*pi/3)',
                  '-1 + 0.3*sin(t - pi)']
"""

#: The shortest complete robot file for it (docs/systems.md shows the same).
ROBOT = """\
robot: snake5_robot
system: snake5.yaml               # the description file, beside this one
joints:                           # joint = offset + alpha: joint 0 is the bent shape
  - {name: j1, base_variable: alpha1, offset: -1,
     limits: {position: [-3, 3], velocity: 10, acceleration: 100}}
  - {name: j2, base_variable: alpha2, offset: -1,
     limits: {position: [-3, 3], velocity: 10, acceleration: 100}}
  - {name: j3, base_variable: alpha3, offset: 1,
     limits: {position: [-3, 3], velocity: 10, acceleration: 100}}
  - {name: j4, base_variable: alpha4, offset: 1,
     limits: {position: [-3, 3], velocity: 10, acceleration: 100}}
hardware: {protocol: mock}
"""


def _tool(name):
    exe = shutil.which(name)
    assert exe, f'{name} is not on PATH (run the tests with scripts/env)'
    return exe


def test_a_generated_five_link_wheeled_snake_plans_and_executes_on_the_twin(
        tmp_path, spawn, ros_domain_id, rclpy_context, wait_until):
    """
    A five-link wheeled snake made with ``gaitplan new chain``, a gait file and a robot file
    beside it, ``gaitctl up DIR/robot.yaml`` (mock) and ``gaitctl execute`` of one cycle: no
    package code edited. The reference is the test's own /odom relative pose over the
    published trajectory against the planner's prediction (within 2 %).
    """
    robot_dir = tmp_path / 'my_robot'
    robot_dir.mkdir()
    made = subprocess.run([_tool('gaitplan'), 'new', 'chain', '--links', '5', '--kind',
                           'wheeled', '--out', str(robot_dir / 'snake5.yaml')],
                          capture_output=True, text=True, timeout=60, check=False)
    assert made.returncode == 0, made.stderr
    (robot_dir / 'snake5.gaits.yaml').write_text(GAITS)
    (robot_dir / 'snake5_robot.yaml').write_text(ROBOT)
    # Four base variables: the numeric route derives it (a symbolic inverse of a 5-link
    # chain's constraints takes minutes), and the CLI says so.
    derived = subprocess.run([_tool('gaitplan'), 'derive', str(robot_dir / 'snake5.yaml')],
                             capture_output=True, text=True, timeout=120, check=False)
    assert derived.returncode == 0, derived.stderr
    assert 'numeric' in derived.stdout, derived.stdout

    suite = spawn([_tool('gaitctl'), 'up', str(robot_dir / 'snake5_robot.yaml'), '--mock'])
    probe = Probe(rclpy_context, name='user_system_probe')
    try:
        wait_until(lambda: probe.client.wait_for_server(timeout_sec=0.5), 60,
                   what='the planner of the user robot')
        wait_until(lambda: probe.joints, 60, what='/joint_states from the mock bridge')
        # The robot's own system by its id (the description's), one cycle, as a user types.
        run = subprocess.run([_tool('gaitctl'), 'execute', 'wheeled_chain5', 'wave',
                              '--cycles', '1', '--period', '4', '--json'],
                             capture_output=True, text=True, timeout=120, check=False)
        assert run.returncode == 0, run.stdout + run.stderr
        traj = probe.trajectories[-1]
        assert list(traj.joint_names) == ['j1', 'j2', 'j3', 'j4']
        t0, t, _ = _trajectory_table(traj)
        end = t0 + t[-1]
        wait_until(lambda: probe.odom and _sec(probe.odom[-1].header.stamp) > end, 10,
                   what='odometry past the end')
        result = json.loads(run.stdout)
        predicted = np.array(result['predicted_net_displacement'])
        measured = probe.relative('SE(2)', t0, end)
        assert np.linalg.norm(predicted[:2]) > 0.05, predicted  # it does move
        assert np.linalg.norm(measured - predicted) <= 0.02 * np.linalg.norm(predicted), \
            (measured, predicted)
        assert suite.alive()
    finally:
        probe.close()
    suite.stop(timeout=20.0)
    assert suite.popen.returncode == 0, suite.output()
