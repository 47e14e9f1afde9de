"""The player in-process: --loop passes, and latched topics replayed latched (recorded QoS)."""

from __future__ import annotations

from pathlib import Path
import threading
import time
from typing import Any

from gait_experiments.bag import BagWriter, default_message, suite_typestore
import numpy as np
import pytest
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability
from rosbags.interfaces import QosTime

pytestmark = pytest.mark.ros
T0 = 1_700_000_000_000_000_000
INF = QosTime(9223372036, 854775807)
LATCHED = Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
              INF, INF, QosLiveliness.AUTOMATIC, INF, False)


def make_bag(path: Path) -> None:
    store = suite_typestore()
    with BagWriter(path) as bag:
        states = bag.add_topic('/states', 'sensor_msgs/msg/JointState')
        traj = bag.add_topic('/trajectory', 'trajectory_msgs/msg/JointTrajectory',
                             offered_qos_profiles=[LATCHED])
        msg = default_message('trajectory_msgs/msg/JointTrajectory', joint_names=['a', 'b'])
        bag.write(traj, T0, store.serialize_cdr(msg, msg.__msgtype__))
        for k in range(20):
            msg = default_message('sensor_msgs/msg/JointState', name=['a'],
                                  position=np.array([float(k)]))
            bag.write(states, T0 + (k + 1) * 5_000_000, store.serialize_cdr(msg,
                                                                             msg.__msgtype__))


def test_loop_replays_until_stopped(tmp_path: Path, rclpy_context: Any) -> None:
    import rclpy

    from gait_experiments.replay import Player, ReplaySettings

    make_bag(tmp_path / 'bag')
    node = rclpy.create_node('player', context=rclpy_context)
    player = Player(node, ReplaySettings(bag=tmp_path / 'bag', loop=True, delay=0.0,
                                         topics=('/states',)))
    stop = threading.Event()
    seen: list[int] = []

    def on_publish(topic: str, stamp: int, wall: int) -> None:
        seen.append(stamp)
        if len(seen) >= 50:
            stop.set()

    stats = player.play(stop, on_publish)
    player.close()
    node.destroy_node()
    assert stats.published == 50 and stats.loops == 2  # two full passes, stopped in the third
    assert seen[:20] == seen[20:40] == [T0 + (k + 1) * 5_000_000 for k in range(20)]


def test_latched_topic_is_replayed_latched(tmp_path: Path, rclpy_context: Any) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from trajectory_msgs.msg import JointTrajectory

    from gait_experiments.replay import Player, ReplaySettings

    make_bag(tmp_path / 'bag')
    node = rclpy.create_node('player', context=rclpy_context)
    player = Player(node, ReplaySettings(bag=tmp_path / 'bag', delay=0.0))
    player.play()
    # A subscriber that joins after the replay still gets the trajectory (transient local).
    late = rclpy.create_node('late', context=rclpy_context)
    got: list[Any] = []
    late.create_subscription(JointTrajectory, '/trajectory', got.append, QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(late)
    end = time.monotonic() + 10
    while not got and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    executor.shutdown()
    player.close()
    late.destroy_node()
    node.destroy_node()
    assert len(got) == 1 and list(got[0].joint_names) == ['a', 'b']
