"""The executor node over DDS: streams a trajectory at rate_hz, rejects bad ones, stop holds."""

import threading
import time

import pytest

pytestmark = pytest.mark.ros


def _point(t, positions, velocities=()):
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectoryPoint

    return JointTrajectoryPoint(positions=list(positions), velocities=list(velocities),
                                time_from_start=Duration(sec=int(t),
                                                         nanosec=int((t % 1) * 1e9)))


def test_executor_streams_rejects_and_holds(ros_process, rclpy_context, wait_until):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from gait_interfaces.msg import ExecutorState
    from sensor_msgs.msg import JointState
    from std_srvs.srv import Trigger
    from trajectory_msgs.msg import JointTrajectory

    proc = ros_process('gait_executor', 'executor_node', '--ros-args', '-p', 'rate_hz:=200.0',
                       '-p', 'joints:=[a, b]', '-p', 'position_min:=[-2.0, -2.0]',
                       '-p', 'position_max:=[2.0, 2.0]', '-p', 'max_velocity:=[5.0, 5.0]',
                       '-p', 'max_acceleration:=[100.0, 100.0]',
                       '-r', '/gait_executor/joint_trajectory:=/my_trajectory')
    node = rclpy.create_node('probe', context=rclpy_context)
    commands, states = [], []
    node.create_subscription(JointState, '/joint_commands',
                             lambda m: commands.append((time.monotonic(), m)), 100)
    node.create_subscription(ExecutorState, '/gait_executor/state', states.append, 10)
    qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = node.create_publisher(JointTrajectory, '/my_trajectory', qos)
    stop = node.create_client(Trigger, '/gait_executor/stop')
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        wait_until(lambda: pub.get_subscription_count() > 0, 15, what='executor subscription')
        wait_until(lambda: states, 10, what='executor state')
        # A trajectory over a limit is rejected with its reason; nothing is commanded.
        bad = JointTrajectory(joint_names=['b', 'a'], points=[_point(0.5, [3.0, 0.0])])
        pub.publish(bad)
        wait_until(lambda: states[-1].rejected >= 1, 5, what='rejection')
        assert 'outside the limits' in states[-1].message and not commands
        # Jumbled joint order, 1 s ramp of joint a to 1.0 with b held at 0.
        traj = JointTrajectory(joint_names=['b', 'a'],
                               points=[_point(1.0, [0.0, 1.0]), _point(3.0, [0.0, 1.5])])
        pub.publish(traj)
        wait_until(lambda: states[-1].mode == ExecutorState.MODE_RUNNING, 5, what='running')
        wait_until(lambda: commands and commands[-1][1].position[0] > 0.6, 5, what='ramp')
        # Pause holds in place; resume goes on from there.
        for name in ('pause', 'resume'):
            client = node.create_client(Trigger, f'/gait_executor/{name}')
            assert client.wait_for_service(timeout_sec=5)
            future = client.call_async(Trigger.Request())
            wait_until(future.done, 5, what=f'{name} answer')
            assert future.result().success, future.result().message
            if name == 'pause':
                wait_until(lambda: states[-1].mode == ExecutorState.MODE_PAUSED, 5,
                           what='paused')
                paused = commands[-1][1].position[0]
                time.sleep(0.3)
                assert commands[-1][1].position[0] == pytest.approx(paused, abs=1e-9)
                # A second pause says what is the case (not 'no trajectory is running').
                again = client.call_async(Trigger.Request())
                wait_until(again.done, 5, what='second pause answer')
                assert not again.result().success
                assert again.result().message.startswith('already paused'), \
                    again.result().message
        wait_until(lambda: commands[-1][1].position[0] > 1.0, 5, what='resumed motion')
        assert stop.wait_for_service(timeout_sec=5)
        future = stop.call_async(Trigger.Request())
        wait_until(future.done, 5, what='stop answer')
        assert future.result().success
        held = commands[-1][1].position[0]
        time.sleep(0.3)
        recent = [m for t, m in commands if t > time.monotonic() - 0.2]
        assert recent and all(m.position[0] == pytest.approx(held, abs=0.02) for m in recent)
        assert all(m.velocity[0] == 0.0 and m.position[1] == 0.0 for m in recent)
        assert states[-1].mode == ExecutorState.MODE_HOLDING
        assert list(commands[-1][1].name) == ['a', 'b']
        resume = node.create_client(Trigger, '/gait_executor/resume')
        future = resume.call_async(Trigger.Request())
        wait_until(future.done, 5, what='resume answer while holding')
        assert not future.result().success
        assert future.result().message == 'nothing to resume: no trajectory is running'
        # Commands arrive at about rate_hz (a loose bound: this is not a timing test).
        span = commands[-1][0] - commands[0][0]
        assert len(commands) / span > 100.0
        assert states[-1].ticks > 0 and states[-1].rate_hz == 200.0
        assert proc.alive()
    finally:
        executor.shutdown()
        node.destroy_node()
