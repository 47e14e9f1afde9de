"""
No node dies from what a peer publishes: malformed messages on every topic a node subscribes.

Real processes over DDS: the executor and the mock bridge of ``sim_vi_snakeboard`` get
JointState and JointTrajectory messages whose arrays disagree with their names, NaN and
infinite values, unknown joints and a shape on the model's singular set; each node must keep
serving (the bridge still turns the executor's commands into /joint_states, the executor still
publishes its ~/state) and log, not raise.
"""

from __future__ import annotations

import math

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.xdist_group('realtime')]

ROBOT = ('--ros-args', '-p', 'robot:=sim_vi_snakeboard')
JOINTS = ['joint1', 'joint2']  # sim_vi_snakeboard's joints (base variables alpha1, alpha2)


def _bad_joint_states():
    from sensor_msgs.msg import JointState

    nan, inf = math.nan, math.inf
    return [
        JointState(name=JOINTS, position=[]),                      # fewer positions than names
        JointState(name=JOINTS, position=[0.1]),
        JointState(name=JOINTS, position=[0.1, 0.2], velocity=[0.0]),
        JointState(name=JOINTS, position=[nan, 0.2]),
        JointState(name=JOINTS, position=[inf, -inf], velocity=[nan, nan]),
        JointState(name=JOINTS, position=[1e300, -1e300]),
        JointState(name=JOINTS, position=[0.3, 0.3]),              # a1 = a2: Omega singular
        JointState(name=['x'] * 1000, position=[0.0] * 1000),
        JointState(name=[*JOINTS, *JOINTS], position=[0.1, 0.2, 0.3, 0.4]),
    ]


def _bad_trajectories():
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    def point(positions, t, velocities=()):
        return JointTrajectoryPoint(positions=positions, velocities=list(velocities),
                                    time_from_start=Duration(sec=t))

    return [
        JointTrajectory(joint_names=JOINTS, points=[point([0.1], 1)]),
        JointTrajectory(joint_names=JOINTS, points=[point([math.nan, 0.0], 1)]),
        JointTrajectory(joint_names=JOINTS, points=[point([0.0, 0.0], 2), point([0.1, 0.1], 1)]),
        JointTrajectory(joint_names=JOINTS, points=[point([0.0, 0.0], 1, [0.0])]),
        JointTrajectory(joint_names=['nope'], points=[point([0.0], 1)]),
        JointTrajectory(joint_names=JOINTS, points=[]),
        JointTrajectory(joint_names=[], points=[point([], 1)]),
    ]


def test_the_executor_and_the_mock_bridge_survive_malformed_messages(
        ros_process, rclpy_context, wait_until):
    import rclpy
    from gait_interfaces.msg import ExecutorState
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from trajectory_msgs.msg import JointTrajectory

    executor_proc = ros_process('gait_executor', 'executor_node', *ROBOT)
    bridge_proc = ros_process('servo_bridge', 'mock_bridge_node', *ROBOT)
    node = rclpy.create_node('malformed_probe', context=rclpy_context)
    states, executor_states = [], []
    node.create_subscription(JointState, '/joint_states', states.append, 10)
    node.create_subscription(ExecutorState, '/gait_executor/state', executor_states.append, 10)
    commands = node.create_publisher(JointState, '/joint_commands', 10)
    latched = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)  # any durability goes
    trajectories = node.create_publisher(JointTrajectory, '/gait_executor/joint_trajectory',
                                         latched)
    spin = SingleThreadedExecutor(context=rclpy_context)
    spin.add_node(node)

    def spun(predicate):
        def check():
            spin.spin_once(timeout_sec=0.05)
            return predicate()
        return check

    try:
        wait_until(spun(lambda: states and executor_states), 60,
                   what='/joint_states and the executor state')
        wait_until(spun(lambda: commands.get_subscription_count() >= 1
                        and trajectories.get_subscription_count() >= 1), 30,
                   what='the nodes subscribing')
        for msg in _bad_joint_states():
            commands.publish(msg)
        for msg in _bad_trajectories():
            trajectories.publish(msg)
        # Both processes live on, and each still answers: the bridge turns the executor's
        # stream of (good) commands into /joint_states, the executor publishes its state.
        n_states, n_exec = len(states), len(executor_states)
        wait_until(spun(lambda: len(states) > n_states + 20 and len(executor_states) > n_exec + 2),
                   30, what='the nodes answering after the malformed messages')
        assert executor_proc.alive(), executor_proc.output()
        assert bridge_proc.alive(), bridge_proc.output()
        assert 'Traceback' not in executor_proc.output() + bridge_proc.output()
    finally:
        spin.shutdown()
        node.destroy_node()
