"""
The executor's ``~/follow_trajectory`` action and its volatile ``~/joint_trajectory`` topic,
in-process: the executor node spins on its own threads, the test's client node on the test's.

References: the joint states the test publishes itself (the goal's actual state), the
trajectories' own knots, and the codes of gait_interfaces/FollowTrajectory (after
control_msgs/FollowJointTrajectory).
"""

import threading
import time

import pytest

pytestmark = pytest.mark.ros

JOINT_STATES = '/exec_action_test/joint_states'


def rclpy_duration(seconds):
    from rclpy.duration import Duration

    return Duration(nanoseconds=round(seconds * 1e9))


def _duration(t):
    from builtin_interfaces.msg import Duration

    return Duration(sec=int(t), nanosec=round((t % 1) * 1e9))


def _traj(names, knots, stamp=None, frame_id=''):
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    msg = JointTrajectory(joint_names=list(names), points=[
        JointTrajectoryPoint(positions=list(q), time_from_start=_duration(t)) for t, q in knots])
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    return msg


class Rig:
    """An in-process executor (joints a, b) and a client node driven by the test thread."""

    def __init__(self, context):
        import rclpy
        from rclpy.action import ActionClient
        from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
        from rclpy.parameter import Parameter
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from gait_executor.executor_node import ExecutorNode
        from gait_interfaces.action import FollowTrajectory
        from gait_interfaces.msg import ExecutorState
        from sensor_msgs.msg import JointState
        from trajectory_msgs.msg import JointTrajectory

        self.context = context
        self.server = ExecutorNode(context=context, parameter_overrides=[
            Parameter('rate_hz', value=200.0), Parameter('joints', value=['a', 'b']),
            Parameter('position_min', value=[-2.0, -2.0]),
            Parameter('position_max', value=[2.0, 2.0]),
            Parameter('max_velocity', value=[10.0, 10.0]),
            Parameter('max_acceleration', value=[1000.0, 1000.0]),
            Parameter('joint_state_topic', value=JOINT_STATES)])
        self.server_exec = MultiThreadedExecutor(num_threads=4, context=context)
        self.server_exec.add_node(self.server)
        self.thread = threading.Thread(target=self.server_exec.spin, daemon=True)
        self.thread.start()
        self.node = rclpy.create_node('exec_action_client', context=context)
        self.exec = SingleThreadedExecutor(context=context)
        self.exec.add_node(self.node)
        self.states = []
        self.node.create_subscription(ExecutorState, '/gait_executor/state',
                                      self.states.append, 10)
        self.joint_pub = self.node.create_publisher(JointState, JOINT_STATES, 10)
        self.topic_pub = self.node.create_publisher(
            JointTrajectory, '/gait_executor/joint_trajectory',
            QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE))
        self.client = ActionClient(self.node, FollowTrajectory, '/gait_executor/follow_trajectory')
        self.Goal = FollowTrajectory.Goal
        self.Result = FollowTrajectory.Result
        self.feedback = []
        assert self.client.wait_for_server(timeout_sec=10.0)

    def close(self):
        self.exec.shutdown()
        self.node.destroy_node()
        self.server_exec.shutdown()
        self.server.shutdown()
        self.server.destroy_node()
        self.thread.join(5.0)

    def spin(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.exec.spin_once(timeout_sec=0.01)

    def spin_until(self, predicate, timeout, what):
        end = time.monotonic() + timeout
        while not predicate():
            assert time.monotonic() < end, f'timed out waiting for {what}'
            self.exec.spin_once(timeout_sec=0.01)

    def joints(self, a, b, velocities=(0.0, 0.0)):
        from sensor_msgs.msg import JointState

        self.joint_pub.publish(JointState(name=['b', 'a'], position=[float(b), float(a)],
                                          velocity=[velocities[1], velocities[0]]))

    def send(self, goal):
        future = self.client.send_goal_async(goal, feedback_callback=self.feedback.append)
        self.spin_until(future.done, 10, 'the goal response')
        handle = future.result()
        assert handle.accepted
        handle.result_future = handle.get_result_async()
        return handle

    def result(self, handle, timeout=10):
        self.spin_until(handle.result_future.done, timeout, 'the result')
        answer = handle.result_future.result()
        return answer.status, answer.result


@pytest.fixture
def rig(rclpy_context):
    rig = Rig(rclpy_context)
    try:
        rig.joints(0.0, 0.0)
        rig.spin_until(lambda: rig.server._have_state, 10, 'the first joint state')
        yield rig
    finally:
        rig.close()


def _id(handle):
    return bytes(handle.goal_id.uuid).hex()


def test_a_goal_is_followed_with_desired_actual_and_error_feedback_and_succeeds(rig):
    from action_msgs.msg import GoalStatus

    handle = rig.send(rig.Goal(trajectory=_traj(['b', 'a'], [(0.4, (0.0, 0.5)),
                                                             (0.8, (0.0, 1.0))])))
    # The measured state the test gives: first a = b = 0 (the fixture), then a = 0.25,
    # b = -0.125 with velocities 0.5 and 0.
    rig.spin_until(lambda: rig.feedback, 5, 'feedback')
    rig.joints(0.25, -0.125, (0.5, 0.0))
    rig.spin_until(lambda: list(rig.feedback[-1].feedback.actual.positions) == [0.25, -0.125],
                   5, 'the new actual state in the feedback')
    rig.spin_until(lambda: rig.states and rig.states[-1].trajectory_id == _id(handle), 5,
                   'the goal id in ~/state')
    status, result = rig.result(handle)
    assert status == GoalStatus.STATUS_SUCCEEDED
    assert result.error_code == rig.Result.SUCCESSFUL, result.error_string
    measured = {(0.0, 0.0): [0.0, 0.0], (0.25, -0.125): [0.5, 0.0]}
    for fb in (m.feedback for m in rig.feedback):
        assert list(fb.joint_names) == ['a', 'b']
        actual = tuple(fb.actual.positions)
        assert list(fb.actual.velocities) == measured[actual]
        assert list(fb.error.positions) == pytest.approx(
            [fb.desired.positions[0] - actual[0], fb.desired.positions[1] - actual[1]],
            abs=1e-12)
        assert list(fb.error.velocities) == pytest.approx(
            [fb.desired.velocities[0] - measured[actual][0], fb.desired.velocities[1]],
            abs=1e-12)
        assert 0.0 <= fb.desired.positions[0] <= 1.0 and fb.desired.positions[1] == 0.0
    # Progress rises to the end, where the last knot is held.
    progress = [m.feedback.progress for m in rig.feedback]
    assert progress == sorted(progress) and progress[-1] <= 1.0
    assert rig.server.sampler.current().positions.tolist() == [1.0, 0.0]


def test_a_goal_that_arrives_after_its_stamp_starts_from_its_first_knot(rig):
    """
    A goal stamped 1 s in the past (a slow round trip) starts on acceptance from its first
    knot instead of cutting into its path (a real robot would lunge to catch up); the
    feedback's start says when, and the trajectory then takes its whole duration.
    """
    from action_msgs.msg import GoalStatus

    now = rig.node.get_clock().now()
    stamp = (now - rclpy_duration(1.0)).to_msg()
    knots = [(0.5, (0.0, 0.0)), (2.0, (1.5, 0.0))]  # holds 0.5 s at 0, then ramps to 1.5
    handle = rig.send(rig.Goal(trajectory=_traj(['a', 'b'], knots, stamp=stamp)))
    rig.spin_until(lambda: len(rig.feedback) >= 3, 5, 'feedback')
    first = rig.feedback[0].feedback
    began = first.start.sec + first.start.nanosec * 1e-9
    sent = now.nanoseconds * 1e-9
    assert sent - 0.05 <= began <= sent + 1.0, (began, sent)
    # Still inside the first knot's hold: a late start at the stamp would be 1 s into the
    # path, at a = 0.5.
    assert max(abs(m.feedback.desired.positions[0]) for m in rig.feedback[:3]) < 1e-9
    status, result = rig.result(handle)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string


def test_a_newer_goal_replaces_the_running_one_and_cancel_holds(rig):
    from action_msgs.msg import GoalStatus
    from gait_interfaces.msg import ExecutorState

    long = _traj(['a'], [(4.0, (1.0,)), (8.0, (1.5,))])
    first = rig.send(rig.Goal(trajectory=long))
    rig.spin(0.3)
    second = rig.send(rig.Goal(trajectory=long))
    status, result = rig.result(first)
    assert status == GoalStatus.STATUS_ABORTED
    assert result.error_code == rig.Result.PREEMPTED
    assert result.error_string == f'replaced by the newer goal {_id(second)}'
    # No hold in between: the newer goal runs at once.
    assert rig.server.sampler.running and rig.server.sampler.trajectory_id == _id(second)
    rig.spin(0.3)
    cancel = second.cancel_goal_async()
    rig.spin_until(cancel.done, 5, 'the cancel answer')
    status, result = rig.result(second)
    assert status == GoalStatus.STATUS_CANCELED
    assert result.error_code == rig.Result.CANCELED
    assert result.error_string.startswith("canceled; holding {'a': ")
    assert not rig.server.sampler.running
    held = rig.server.sampler.current().positions.tolist()
    rig.spin(0.3)
    assert rig.server.sampler.current().positions.tolist() == held
    assert 0.0 < held[0] < 1.0
    rig.spin_until(lambda: rig.states[-1].mode == ExecutorState.MODE_HOLDING, 5, 'holding')


def test_invalid_goals_end_with_their_codes_and_leave_the_running_goal_alone(rig):
    from action_msgs.msg import GoalStatus
    from gait_interfaces.msg import JointTolerance

    running = rig.send(rig.Goal(trajectory=_traj(['a'], [(5.0, (1.0,))])))
    past = rig.node.get_clock().now().to_msg()
    past.sec -= 100
    cases = [
        (rig.Goal(trajectory=_traj(['a', 'c'], [(1.0, (0.0, 0.0))])),
         rig.Result.INVALID_JOINTS, "unknown joint 'c'"),
        (rig.Goal(trajectory=_traj(['a'], [(1.0, (3.0,))])),
         rig.Result.INVALID_GOAL, 'outside the limits'),
        (rig.Goal(trajectory=_traj(['a'], [])), rig.Result.INVALID_GOAL, 'no points'),
        (rig.Goal(trajectory=_traj(['a'], [(1.0, (0.5,))], stamp=past)),
         rig.Result.OLD_HEADER_TIMESTAMP, 'old trajectory'),
        (rig.Goal(trajectory=_traj(['a'], [(1.0, (0.5,))]),
                  path_tolerance=[JointTolerance(name='z', position=0.1)]),
         rig.Result.INVALID_JOINTS, "unknown joint 'z'"),
        (rig.Goal(trajectory=_traj(['a'], [(1.0, (0.5,))]),
                  goal_tolerance=[JointTolerance(name='a', position=float('nan'))]),
         rig.Result.INVALID_GOAL, 'non-finite position tolerance'),
    ]
    for goal, code, text in cases:
        status, result = rig.result(rig.send(goal))
        assert status == GoalStatus.STATUS_ABORTED, text
        assert result.error_code == code and text in result.error_string, result.error_string
    assert rig.server.sampler.trajectory_id == _id(running) and rig.server.sampler.running
    assert running.status == GoalStatus.STATUS_EXECUTING


def test_path_and_goal_tolerances_abort_with_their_codes(rig):
    from action_msgs.msg import GoalStatus
    from gait_interfaces.msg import ExecutorState, JointTolerance

    # The measured joints stay at 0 while a is commanded to 1 over 1 s: 0.05 is exceeded.
    handle = rig.send(rig.Goal(trajectory=_traj(['a'], [(1.0, (1.0,))]),
                               path_tolerance=[JointTolerance(name='a', position=0.05)]))
    status, result = rig.result(handle)
    assert status == GoalStatus.STATUS_ABORTED
    assert result.error_code == rig.Result.PATH_TOLERANCE_VIOLATED, result.error_string
    assert "joint 'a': position error" in result.error_string and 'holding' in result.error_string
    rig.spin_until(lambda: rig.states[-1].mode == ExecutorState.MODE_HOLDING, 5, 'holding')
    held = rig.server.sampler.current().positions[0]
    assert 0.05 < held < 1.0
    # Goal tolerance: b commanded to 0.2, measured 0: not within 0.01 after 0.3 s.
    goal_tol = [JointTolerance(name='b', position=0.01)]
    handle = rig.send(rig.Goal(trajectory=_traj(['b'], [(0.3, (0.2,))]),
                               goal_tolerance=goal_tol, goal_time_tolerance=_duration(0.3)))
    status, result = rig.result(handle)
    assert result.error_code == rig.Result.GOAL_TOLERANCE_VIOLATED, result.error_string
    assert status == GoalStatus.STATUS_ABORTED and "joint 'b'" in result.error_string
    # Measured at the end position (a held, b 0.2): within the goal tolerance, success.
    rig.joints(held, 0.2)
    rig.spin(0.2)
    handle = rig.send(rig.Goal(trajectory=_traj(['b'], [(0.3, (0.2,))]),
                               goal_tolerance=goal_tol, goal_time_tolerance=_duration(0.3)))
    status, result = rig.result(handle)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string


def test_a_topic_message_preempts_the_goal_its_frame_id_is_ignored_and_empty_holds(rig):
    from action_msgs.msg import GoalStatus
    from gait_interfaces.msg import ExecutorState

    handle = rig.send(rig.Goal(trajectory=_traj(['a'], [(5.0, (1.0,))])))
    rig.spin_until(lambda: rig.topic_pub.get_subscription_count() > 0, 10, 'the subscription')
    rig.topic_pub.publish(_traj(['a'], [(5.0, (-1.0,))], frame_id='gait_planner-7-KD_phi1'))
    status, result = rig.result(handle)
    assert status == GoalStatus.STATUS_ABORTED and result.error_code == rig.Result.PREEMPTED
    assert result.error_string == \
        'replaced by the trajectory topic-1 on /gait_executor/joint_trajectory'
    rig.spin_until(lambda: rig.states and rig.states[-1].trajectory_id == 'topic-1', 5,
                   'the topic trajectory running')
    assert rig.states[-1].mode == ExecutorState.MODE_RUNNING
    # An empty trajectory stops and holds, as with joint_trajectory_controller.
    rig.topic_pub.publish(_traj(['a'], []))
    rig.spin_until(lambda: rig.states[-1].mode == ExecutorState.MODE_HOLDING, 5, 'holding')
    assert not rig.server.sampler.running


def test_a_restarted_executor_does_not_take_a_trajectory_published_before_it(rclpy_context):
    """The topic is volatile: a latched message from before the executor's start is not read."""
    import rclpy
    from rclpy.executors import MultiThreadedExecutor
    from rclpy.parameter import Parameter
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from gait_executor.executor_node import ExecutorNode
    from trajectory_msgs.msg import JointTrajectory

    node = rclpy.create_node('latched_publisher', context=rclpy_context)
    latched = node.create_publisher(JointTrajectory, '/latched_test/joint_trajectory',
                                    QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                               durability=DurabilityPolicy.TRANSIENT_LOCAL))
    latched.publish(_traj(['a'], [(30.0, (1.0,))]))
    server = ExecutorNode(context=rclpy_context, parameter_overrides=[
        Parameter('joints', value=['a', 'b']),
        Parameter('trajectory_topic', value='/latched_test/joint_trajectory')])
    spinner = MultiThreadedExecutor(num_threads=2, context=rclpy_context)
    spinner.add_node(node)
    spinner.add_node(server)
    try:
        end = time.monotonic() + 10.0
        while latched.get_subscription_count() == 0:
            assert time.monotonic() < end, 'the executor did not subscribe'
            spinner.spin_once(timeout_sec=0.01)
        end = time.monotonic() + 1.5
        while time.monotonic() < end:
            spinner.spin_once(timeout_sec=0.01)
        assert server._received == 0 and not server.sampler.running
    finally:
        spinner.shutdown()
        server.shutdown()
        server.destroy_node()
        node.destroy_node()


def test_follow_trajectory_carries_control_msgs_fields_and_codes():
    """The codes and fields of control_msgs/FollowJointTrajectory (its published values)."""
    from gait_interfaces.action import FollowTrajectory

    r = FollowTrajectory.Result
    assert (r.SUCCESSFUL, r.INVALID_GOAL, r.INVALID_JOINTS, r.OLD_HEADER_TIMESTAMP,
            r.PATH_TOLERANCE_VIOLATED, r.GOAL_TOLERANCE_VIOLATED) == (0, -1, -2, -3, -4, -5)
    assert len({r.PREEMPTED, r.CANCELED, 0, -1, -2, -3, -4, -5}) == 8
    goal = FollowTrajectory.Goal.get_fields_and_field_types()
    assert goal == {'trajectory': 'trajectory_msgs/JointTrajectory',
                    'path_tolerance': 'sequence<gait_interfaces/JointTolerance>',
                    'goal_tolerance': 'sequence<gait_interfaces/JointTolerance>',
                    'goal_time_tolerance': 'builtin_interfaces/Duration'}
    feedback = FollowTrajectory.Feedback.get_fields_and_field_types()
    assert {'header', 'joint_names', 'desired', 'actual', 'error', 'progress'} <= set(feedback)
    assert feedback['actual'] == 'trajectory_msgs/JointTrajectoryPoint'
    assert set(r.get_fields_and_field_types()) == {'error_code', 'error_string'}
