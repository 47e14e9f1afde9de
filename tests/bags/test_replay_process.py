"""
``gaitctl replay`` as a process: recorded timing at rate 1 and 2, topic selection, remap,
start offset and /clock, seen by a subscriber in the test process.

The timing check is a correctness check of the scheduler with a generous tolerance: the
median error of the received inter-message intervals against the recorded ones (divided by
the rate) must be under 2 ms. It is not a speed benchmark (see benchmarks/bench_bags.py).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
import contextlib
from pathlib import Path
import random
import sys
import threading
import time
from typing import Any

from gait_experiments.bag import BagWriter, default_message, suite_typestore
import numpy as np
import pytest

# Timing-sensitive: these run one at a time on one worker (see conftest.py).
pytestmark = [pytest.mark.ros, pytest.mark.xdist_group('realtime')]
ROOT = Path(__file__).resolve().parents[2]
GAITCTL = ROOT / 'ros2_ws' / 'install' / 'gait_bringup' / 'lib' / 'gait_bringup' / 'gaitctl'
T0 = 1_700_000_000_000_000_000


def make_bag(path: Path) -> list[int]:
    """Write /replay_a at irregular intervals (2-30 ms, 2 s) and /replay_b at 20 Hz."""
    store = suite_typestore()
    rng = random.Random(7)
    stamps, t = [], 0
    while t < 2_000_000_000:
        stamps.append(T0 + t)
        t += rng.randrange(2_000_000, 30_000_000)
    events = [(s, '/replay_a', k) for k, s in enumerate(stamps)]
    events += [(T0 + k * 50_000_000 + 1000, '/replay_b', k) for k in range(40)]
    with BagWriter(path) as bag:
        ids = {'/replay_a': bag.add_topic('/replay_a', 'sensor_msgs/msg/JointState'),
               '/replay_b': bag.add_topic('/replay_b', 'sensor_msgs/msg/JointState')}
        for stamp, topic, k in sorted(events):
            msg = default_message('sensor_msgs/msg/JointState', name=['j'],
                                  position=np.array([float(k)]))
            bag.write(ids[topic], stamp, store.serialize_cdr(msg, msg.__msgtype__))
    return stamps


@contextlib.contextmanager
def listening(context: Any, topics: dict[str, Any]) -> Iterator[dict[str, list]]:
    """Subscribe to ``topics`` (name: type) and collect (receive ns, message) in a thread."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    node = rclpy.create_node('replay_listener', context=context)
    received: dict[str, list] = {name: [] for name in topics}
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    for name, msg_type in topics.items():
        # /clock is best effort, as rosbag2's player and rclcpp's ClockQoS have it.
        qos = QoSProfile(depth=10000, reliability=ReliabilityPolicy.BEST_EFFORT
                         if name == '/clock' else ReliabilityPolicy.RELIABLE)
        node.create_subscription(
            msg_type, name, lambda m, n=name: received[n].append((time.monotonic_ns(), m)),
            qos)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    done = threading.Event()

    def spin() -> None:
        while not done.is_set():
            executor.spin_once(timeout_sec=0.05)

    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    try:
        yield received
    finally:
        done.set()
        thread.join(2.0)
        executor.shutdown()
        node.destroy_node()


def run_replay(spawn: Callable[..., Any], wait_until: Callable[..., None],
               *args: str) -> Any:
    proc = spawn([sys.executable, str(GAITCTL), 'replay', *args, '--delay', '0.5',
                  '--wait-for-subscribers', '1'])
    wait_until(lambda: not proc.alive(), 30, what='replay to finish')
    assert proc.popen.returncode == 0, proc.output()
    return proc


@pytest.fixture
def bag(tmp_path: Path) -> tuple[Path, list[int]]:
    path = tmp_path / 'timing'
    return path, make_bag(path)


@pytest.mark.parametrize('rate', [1.0, 2.0])
def test_intervals_follow_the_recording(bag: tuple[Path, list[int]], rate: float,
                                        rclpy_context: Any, spawn: Callable[..., Any],
                                        wait_until: Callable[..., None]) -> None:
    from sensor_msgs.msg import JointState

    path, stamps = bag
    with listening(rclpy_context, {'/replay_a': JointState}) as received:
        run_replay(spawn, wait_until, str(path), '--topics', '/replay_a', '--rate', str(rate))
        # Delivery may lag the publisher on a loaded machine: wait for the last message.
        with contextlib.suppress(AssertionError):
            wait_until(lambda: len(received['/replay_a']) >= len(stamps), 10,
                       what='all replayed messages')
    got = received['/replay_a']
    ks = [int(m.position[0]) for _, m in got]
    assert ks == list(range(len(stamps))), 'messages lost, duplicated or reordered'
    wall = np.array([t for t, _ in got], dtype=float)
    recorded = np.array(stamps, dtype=float)
    errors = np.abs(np.diff(wall) - np.diff(recorded) / rate) * 1e-6  # ms
    total = (wall[-1] - wall[0]) / (recorded[-1] - recorded[0])
    print(f'\nrate {rate}: interval error p50 {np.median(errors):.3f} ms, p99 '
          f'{np.percentile(errors, 99):.3f} ms, duration ratio {total * rate:.4f}')
    assert np.median(errors) < 2.0
    assert total == pytest.approx(1 / rate, rel=0.02)  # scaled, no drift


def test_topics_remap_start_and_clock(bag: tuple[Path, list[int]], rclpy_context: Any,
                                      spawn: Callable[..., Any],
                                      wait_until: Callable[..., None]) -> None:
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    path, _ = bag
    with listening(rclpy_context, {'/replay_a': JointState, '/renamed': JointState,
                                   '/clock': Clock}) as received:
        run_replay(spawn, wait_until, str(path), '--topics', '/replay_b', '--remap',
                   '/replay_b:=/renamed', '--start', '1.0', '--clock', '50')
        time.sleep(0.2)
    assert received['/replay_a'] == []
    ks = [int(m.position[0]) for _, m in received['/renamed']]
    assert ks == list(range(20, 40))  # messages from 1.0 s on (20 Hz)
    clock = [m.clock.sec * 1_000_000_000 + m.clock.nanosec for _, m in received['/clock']]
    assert len(clock) >= 20  # 50 Hz over about 1 s
    assert clock == sorted(clock)
    assert clock[0] >= T0 + 1_000_000_000 and clock[-1] <= T0 + 2_100_000_000


def test_bad_arguments_are_reported(bag: tuple[Path, list[int]], tmp_path: Path) -> None:
    import subprocess

    path, _ = bag
    # A bad bag exits 1; a bad argument is a usage error (2), found before any ROS set-up.
    for args, needle, code in (([str(path), '--topics', '/nope'], "['/nope'] not in bag", 1),
                               ([str(tmp_path / 'missing')], 'not a directory', 1),
                               ([str(path), '--rate', '0'], 'rate must be in [0.001, 1000]', 2),
                               ([str(path), '--remap', 'abc'], 'not of the form', 2),
                               ([str(path), '--remap', '/replay_a:=bad!name'],
                                "'bad!name' is not a valid topic name", 2)):
        result = subprocess.run([sys.executable, str(GAITCTL), 'replay', *args],
                                capture_output=True, text=True, timeout=60, check=False)
        assert result.returncode == code and needle in result.stderr, result.stderr
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
