"""
The planner survives what clients send, reads no file a request names, and runs goals for its
own robot only: in-process (the node's own callbacks) and over DDS with real processes.
"""

import math
import shutil
import subprocess
import threading
import time
import uuid

import pytest

pytestmark = pytest.mark.ros

SECRET = 'hunter2-top-secret-line'


def _odom(stamp, x=0.0, y=0.0, yaw=0.0):
    from nav_msgs.msg import Odometry

    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(stamp), int(stamp % 1 * 1e9)
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = math.sin(yaw / 2), \
        math.cos(yaw / 2)
    return msg


def test_odometry_of_another_fiber_or_not_finite_is_dropped_not_raised():
    from gait_mechanics.lie import group_by_name
    from gait_planner.planner_node_action import OdomHistory

    history = OdomHistory()
    history.group = group_by_name('SO(2)')
    for k in range(5):
        history.add(1.0 + k, _odom(1.0 + k, yaw=0.5 * k))
    assert history.at(3.0).tolist() == pytest.approx([1.0])
    # A goal for a fiber of another dimension: the history starts afresh (it raised
    # IndexError: index 2 is out of bounds, and the planner died).
    history.group = group_by_name('SE(2)')
    assert history.at(3.0) is None
    for k in range(5, 10):
        history.add(1.0 + k, _odom(1.0 + k, x=0.1 * k, yaw=0.5 * k))
    assert history.at(7.0).tolist() == pytest.approx([0.6, 0.0, 3.0])
    # A pose or stamp that is not finite is dropped (round(nan) raised ValueError).
    history.add(11.0, _odom(11.0, x=math.nan))
    msg = _odom(11.5)
    msg.pose.pose.orientation.z = math.inf
    history.add(11.5, msg)
    history.add(math.nan, _odom(12.0))
    assert history.latest_stamp() == 10.0
    history.add(12.0, _odom(12.0, x=1.2, yaw=0.5 * 11))
    assert history.at(12.0).tolist() == pytest.approx([1.2, 0.0, 5.5])
    # The same group again keeps the history.
    history.group = group_by_name('SE(2)')
    assert history.latest_stamp() == 12.0


class _Handle:
    """The parts of a ServerGoalHandle the server uses; ``execute()`` runs ``on_execute``."""

    def __init__(self, request, on_execute=None):
        from unique_identifier_msgs.msg import UUID

        self.request = request
        self.aborted = False
        self.is_cancel_requested = False
        self.is_active = True
        self.goal_id = UUID(uuid=list(uuid.uuid4().bytes))
        self.on_execute = on_execute

    def abort(self):
        self.aborted = True
        self.is_active = False

    def publish_feedback(self, feedback):
        pass

    def execute(self):
        self.on_execute(self)


def test_a_goal_for_another_robot_is_refused_and_preempts_nothing(rclpy_context, wait_until):
    from gait_interfaces.msg import GaitRequest
    from gait_interfaces.action import ExecuteGait
    from rclpy.parameter import Parameter

    from gait_planner.planner_node import PlannerNode

    node = PlannerNode(context=rclpy_context,
                       parameter_overrides=[Parameter('robot', value='sim_vi_snakeboard')])
    server = node._action
    started, results = [], {}
    release = threading.Event()

    def body(handle, serial):  # stands in for planning and following the executor
        started.append(handle.request.request.gait)
        while serial == server._newest and not release.is_set():
            time.sleep(0.005)
        return server._preempted(handle, None, 'while running')

    server._execute = body

    def submit(name, **goal):  # accepted as the action server does, then executed
        threads = []

        def execute(handle):
            threads.append(threading.Thread(target=lambda: results.__setitem__(
                name, (handle, server.execute_callback(handle)))))
            threads[0].start()

        goal_msg = ExecuteGait.Goal(request=GaitRequest(cycles=1, **goal))
        server.handle_accepted_callback(_Handle(goal_msg, execute))
        return threads[0]

    try:
        running = submit('own', robot='sim_vi_snakeboard', gait='KD_phi1')
        wait_until(lambda: started == ['KD_phi1'], 10.0, what='the goal to start')
        for name, goal in (('robot', {'robot': 'sim_snakeboard', 'gait': 'KD_phi1'}),
                           ('system', {'system': 'pivoting_snake', 'gait': 'phi1'})):
            submit(name, **goal).join(10.0)
            handle, result = results[name]
            assert handle.aborted and result.success is False
            assert 'executes on the running robot only' in result.message
        assert "runs robot 'sim_vi_snakeboard', not 'sim_snakeboard'" in \
            results['robot'][1].message
        assert "is a 'vi_snakeboard', not 'pivoting_snake'" in results['system'][1].message
        # The running goal went on: the refused ones preempted nothing and never started.
        assert 'own' not in results and started == ['KD_phi1'] and server._newest == 1
        # The running robot's system is the running robot.
        submit('same', system='vi_snakeboard', gait='KD_phi2')
        wait_until(lambda: started == ['KD_phi1', 'KD_phi2'], 10.0, what='the next goal')
        running.join(10.0)
        assert 'preempted' in results['own'][1].message
    finally:
        release.set()
        node.destroy_node()


def test_callbacks_answer_when_the_core_or_a_conversion_fails(rclpy_context, monkeypatch):
    from gait_interfaces.msg import GaitRequest
    from gait_interfaces.srv import ListGaits, PlanGait
    from gait_planner import planner_node, planning
    from gait_planner.planner_node import PlannerNode

    node = PlannerNode(context=rclpy_context)
    try:
        def broken(*args, **kwargs):
            raise RuntimeError('x' * 100_000)

        with monkeypatch.context() as patch:
            patch.setattr(planning, 'known_systems', broken)
            patch.setattr(planner_node, 'trajectory_msg', broken)
            listing = node.list_gaits_callback(ListGaits.Request(), ListGaits.Response())
            plan = node.plan_gait_callback(PlanGait.Request(request=GaitRequest(
                robot='sim_trikke', gait='phi1', cycles=1)), PlanGait.Response())
        for answer, what in ((listing, 'list_gaits'), (plan, 'plan_gait')):
            assert answer.success is False
            assert answer.message.startswith(f'internal error in {what}: RuntimeError(')
            assert len(answer.message) <= planning.MESSAGE_LIMIT + 100
        good = node.plan_gait_callback(PlanGait.Request(request=GaitRequest(
            robot='sim_trikke', gait='phi1', cycles=1)), PlanGait.Response())
        assert good.success, good.message
    finally:
        node.destroy_node()


def test_allowed_robot_dirs_lets_requests_name_files_there_only(rclpy_context, tmp_path):
    from gait_interfaces.msg import GaitRequest
    from gait_interfaces.srv import ListGaits, PlanGait
    from rclpy.parameter import Parameter

    from gait_planner.planner_node import PlannerNode
    from gait_common.robot_config import load_robot

    allowed = tmp_path / 'robots'
    allowed.mkdir()
    mine = allowed / 'sim_trikke.yaml'
    mine.write_text(load_robot('sim_trikke').path.read_text())
    secret = tmp_path / 'secret.yaml'
    secret.write_text(SECRET)
    for overrides in ([], [Parameter('allowed_robot_dirs', value=[str(allowed)])]):
        node = PlannerNode(context=rclpy_context, parameter_overrides=overrides)
        try:
            answers = [node.plan_gait_callback(
                PlanGait.Request(request=GaitRequest(robot=str(path), gait='phi1', cycles=1)),
                PlanGait.Response())
                for path in (mine, secret)]
            listing = node.list_gaits_callback(ListGaits.Request(robot=str(mine)),
                                               ListGaits.Response())
        finally:
            node.destroy_node()
        assert answers[0].success is bool(overrides), answers[0].message
        assert listing.success is bool(overrides), listing.message
        assert not answers[1].success and SECRET not in answers[1].message
        assert 'is not a robot id' in answers[1].message


# --- over DDS, with real processes ------------------------------------------------------------

def _call(node, srv_type, name, request, timeout=30.0):
    from rclpy.executors import SingleThreadedExecutor

    client = node.create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=timeout), f'{name} did not appear'
    future = client.call_async(request)
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    try:
        executor.spin_until_future_complete(future, timeout_sec=timeout)
    finally:
        executor.remove_node(node)
        executor.shutdown()
    assert future.done(), f'{name} did not answer'
    return future.result()


@pytest.mark.xdist_group('realtime')
def test_a_peer_cannot_read_files_through_plan_or_list_over_dds(ros_process, rclpy_context,
                                                                tmp_path):
    import rclpy
    from gait_interfaces.msg import GaitRequest
    from gait_interfaces.srv import ListGaits, PlanGait

    secret = tmp_path / 'robot.yaml'
    secret.write_text(f'{SECRET}\n')
    proc = ros_process('gait_planner', 'planner_node', '--ros-args', '-p', 'robot:=sim_trikke')
    node = rclpy.create_node('file_probe', context=rclpy_context)
    try:
        for path in ('/etc/passwd', str(secret)):
            plan = _call(node, PlanGait, '/gait_planner/plan_gait',
                         PlanGait.Request(request=GaitRequest(robot=path, gait='phi1', cycles=1)))
            listing = _call(node, ListGaits, '/gait_planner/list_gaits',
                            ListGaits.Request(robot=path))
            for answer in (plan, listing):
                assert answer.success is False
                assert 'is not a robot id' in answer.message, answer.message
                assert 'root:' not in answer.message and SECRET not in answer.message
        # Unbounded request text comes back capped.
        answer = _call(node, PlanGait, '/gait_planner/plan_gait',
                       PlanGait.Request(request=GaitRequest(
                           robot='sim_trikke', gait='g' * 1_000_000, cycles=1)))
        assert answer.success is False and '(1000000 characters)' in answer.message
        assert len(answer.message) < 1000
        assert proc.alive()
    finally:
        node.destroy_node()


def _gaitctl(*args, timeout=90):
    exe = shutil.which('gaitctl')
    assert exe, 'gaitctl is not on PATH (run the tests with scripts/env)'
    return subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout)


@pytest.mark.slow
@pytest.mark.xdist_group('realtime')
def test_the_suite_refuses_other_robots_goals_and_survives_bad_odometry(
        spawn, ros_domain_id, rclpy_context, wait_until):
    import rclpy
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState

    suite = spawn([shutil.which('gaitctl'), 'up', 'sim_vi_snakeboard', '--mock'])
    node = rclpy.create_node('robustness_probe', context=rclpy_context)
    joints = []
    node.create_subscription(JointState, '/joint_states', joints.append, 10)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    try:
        def spun_joints():
            executor.spin_once(timeout_sec=0.1)
            return bool(joints)

        wait_until(spun_joints, 60, what='/joint_states from the mock bridge')
        # Only now a second /odom publisher (gaitctl up refuses a domain that has one).
        odom_pub = node.create_publisher(Odometry, '/odom', 10)
        # The running robot's own goal runs, and measures its odometry.
        own = _gaitctl('execute', 'sim_vi_snakeboard', 'KD_phi1', '--period', '2.0')
        assert own.returncode == 0, own.stdout + own.stderr
        assert 'measured net:' in own.stdout
        # Odometry no pose can come from (another peer on /odom): dropped, the planner lives.
        for _ in range(5):
            msg = _odom(time.time(), x=math.nan)
            msg.pose.pose.orientation.w = math.nan
            odom_pub.publish(msg)
            executor.spin_once(timeout_sec=0.05)
        time.sleep(1.0)
        listing = _gaitctl('list', 'sim_vi_snakeboard', '--timeout', '30')
        assert listing.returncode == 0, listing.stderr
        # Another robot of the catalog, and a system of another fiber: refused, not run.
        other = _gaitctl('execute', 'sim_snakeboard', 'KD_phi1')
        assert other.returncode == 1, other.stdout + other.stderr
        assert "runs robot 'sim_vi_snakeboard', not 'sim_snakeboard'" in other.stderr
        fiber = _gaitctl('execute', 'pivoting_snake', 'phi1')
        assert fiber.returncode == 1, fiber.stdout + fiber.stderr
        assert "is a 'vi_snakeboard', not 'pivoting_snake'" in fiber.stderr
        # Then the robot's own goal again (the sequence killed the planner here).
        again = _gaitctl('execute', 'sim_vi_snakeboard', 'KD_phi1', '--period', '2.0')
        assert again.returncode == 0, again.stdout + again.stderr
        assert suite.alive(), suite.output()
        assert 'Traceback' not in suite.output(), suite.output()
    finally:
        executor.shutdown()
        node.destroy_node()
    suite.stop(timeout=20.0)
    assert suite.popen.returncode == 0, suite.output()
