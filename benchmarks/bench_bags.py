"""
Benchmark of the bag tools: recording throughput, maximum sustained rate, replay timing.

Run: ``scripts/env python benchmarks/bench_bags.py [--quick]``. Prints figures:

1. Writer alone (no ROS): JointState messages/s and MB/s into split MCAP files.
2. ``recorder_node`` as a process, fed by ``gait_experiments.traffic`` (another process):
   JointState at 1 kHz on 10 topics for a few seconds: messages/s and MB/s recorded, and the
   share of the published messages that reached the bag.
3. Maximum sustained rate: the aggregate rate (10 topics) is raised step by step until the
   bag keeps less than 99.9 % of what was published or the publisher cannot keep up; the
   highest rate kept is reported (on this machine the Python publisher may be the limit).
4. Replay timing: a 1 kHz bag replayed by the in-process player: lateness of each publish
   behind its absolute deadline (p50, p99) and the receive-interval error seen by a
   subscriber (in another process context of the same interpreter), p50 and p99.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RECORDER = ROOT / 'ros2_ws' / 'install' / 'gait_experiments' / 'lib' / 'gait_experiments' / \
    'recorder_node'


def ros_env() -> dict[str, str]:
    """Return an environment on a private ROS domain with localhost discovery."""
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(random.Random(os.getpid()).randrange(101, 200))
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    return env


def joint_state_bytes(k: int) -> bytes:
    """Return a 6-joint JointState in CDR."""
    from gait_experiments.bag import default_message, suite_typestore

    msg = default_message('sensor_msgs/msg/JointState', name=[f'joint_{j}' for j in range(6)],
                          position=np.full(6, float(k)), velocity=np.zeros(6))
    return bytes(suite_typestore().serialize_cdr(msg, msg.__msgtype__))


def bench_writer(tmp: Path, n: int) -> None:
    """Print the pure writer's throughput."""
    from gait_experiments.bag import BagWriter

    data = joint_state_bytes(1)
    start = time.perf_counter()
    with BagWriter(tmp / 'writer', max_split_duration=1.0) as bag:
        ids = [bag.add_topic(f'/js_{i}', 'sensor_msgs/msg/JointState') for i in range(10)]
        t0 = time.time_ns()
        for k in range(n):
            bag.write(ids[k % 10], t0 + k * 100_000, data)  # 10 kHz aggregate, bag time
    elapsed = time.perf_counter() - start
    size = sum(f.stat().st_size for f in (tmp / 'writer').glob('*.mcap'))
    print(f'writer alone: {n / elapsed:,.0f} msg/s, {size / elapsed / 1e6:.1f} MB/s '
          f'({len(data)} B JointState, {n} messages, {len(bag.files)} split files)')


def record_run(tmp: Path, name: str, rate: float, topics: int, duration: float,
               env: dict[str, str]) -> tuple[float, int, int, float, float]:
    """
    Record ``topics`` x ``rate`` Hz for ``duration`` s.

    :returns: (recorded fraction, recorded count, published count, MB written, achieved
        aggregate publish rate).
    """
    from gait_experiments.bag import BagReader

    bag = tmp / name
    topic_list = '[' + ','.join(f"'/traffic_{i}'" for i in range(topics)) + ']'
    rec = subprocess.Popen([sys.executable, str(RECORDER), '--ros-args', '-p',
                            f'output:={bag}', '-p', f'topics:={topic_list}'], env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                           start_new_session=True)
    time.sleep(1.0)
    start = time.monotonic()
    pub = subprocess.run([sys.executable, '-m', 'gait_experiments.traffic', '--rate', str(rate),
                          '--topics', str(topics), '--duration', str(duration),
                          '--wait-subscribers', '1'], env=env, capture_output=True, text=True,
                         timeout=duration + 60, check=False)
    publish_time = time.monotonic() - start
    time.sleep(0.5)
    os.killpg(rec.pid, signal.SIGINT)
    rec.wait(30)
    published = int(rate * duration) * topics
    with BagReader(bag) as reader:
        recorded = reader.message_count
    size = sum(f.stat().st_size for f in bag.glob('*.mcap')) / 1e6
    took = float(pub.stdout.rsplit(' in ', 1)[-1].split()[0]) if ' in ' in pub.stdout \
        else publish_time
    achieved = published / max(took, 1e-3)
    if pub.returncode != 0:
        print(pub.stderr[-2000:])
    shutil.rmtree(bag, ignore_errors=True)
    return recorded / published, recorded, published, size, achieved


def bench_recording(tmp: Path, env: dict[str, str], duration: float,
                    steps: list[float]) -> None:
    """Print the 1 kHz x 10 topics figures and the maximum sustained rate."""
    kept, recorded, published, size, achieved = record_run(tmp, 'r1k', 1000.0, 10, duration,
                                                           env)
    print(f'recorder_node, JointState 1 kHz x 10 topics for {duration:g} s: '
          f'{recorded / duration:,.0f} msg/s, {size / duration:.2f} MB/s recorded, '
          f'{100 * kept:.2f} % of {published} published kept '
          f'(publisher achieved {achieved:,.0f} msg/s)')
    best = 0.0
    for rate in steps:
        kept, recorded, published, size, achieved = record_run(
            tmp, f'r{int(rate)}', rate, 10, duration, env)
        print(f'  10 topics x {rate:,.0f} Hz ({10 * rate:,.0f} msg/s asked, publisher '
              f'{achieved:,.0f} msg/s): kept {100 * kept:.2f} %')
        if kept >= 0.999 and achieved >= 0.9 * 10 * rate:
            best = 10 * rate
        else:
            break
    print(f'maximum sustained recording rate: {best:,.0f} msg/s of 6-joint JointState '
          '(highest step kept at >= 99.9 % with the publisher on schedule)')


def bench_replay(tmp: Path, env: dict[str, str], seconds: float) -> None:
    """Print the replay scheduler's lateness and the receive-interval error."""
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')})
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState

    from gait_experiments.bag import BagWriter
    from gait_experiments.replay import Player, ReplaySettings

    bag = tmp / 'replay'
    n = int(seconds * 1000)
    t0 = time.time_ns()
    data = joint_state_bytes(0)
    with BagWriter(bag) as writer:
        topic = writer.add_topic('/bench_replay', 'sensor_msgs/msg/JointState')
        for k in range(n):
            writer.write(topic, t0 + k * 1_000_000, data)
    contexts = [Context(), Context()]
    for ctx in contexts:
        rclpy.init(context=ctx)
    player_node = rclpy.create_node('bench_player', context=contexts[0])
    listener = rclpy.create_node('bench_listener', context=contexts[1])
    received: list[int] = []
    listener.create_subscription(JointState, '/bench_replay',
                                 lambda _m: received.append(time.monotonic_ns()), 1000)
    executor = SingleThreadedExecutor(context=contexts[1])
    executor.add_node(listener)
    done = threading.Event()
    def spin() -> None:
        while not done.is_set():
            executor.spin_once(timeout_sec=0.05)

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    player = Player(player_node, ReplaySettings(bag=bag, delay=1.5))
    stats = player.play()
    time.sleep(0.3)
    done.set()
    spinner.join(2)
    player.close()
    print(f'replay of {n} messages at 1 kHz: publish lateness behind the deadline p50 '
          f'{stats.lateness_p50 * 1e3:.3f} ms, p99 {stats.lateness_p99 * 1e3:.3f} ms, max '
          f'{stats.lateness_max * 1e3:.3f} ms')
    if len(received) > 2:
        errors = np.abs(np.diff(np.array(received, dtype=float)) - 1e6) * 1e-6
        print(f'  received {len(received)}/{n}; receive-interval error p50 '
              f'{np.median(errors):.3f} ms, p99 {np.percentile(errors, 99):.3f} ms '
              '(subscriber in the same process)')
    for node, ctx in ((player_node, contexts[0]), (listener, contexts[1])):
        node.destroy_node()
        rclpy.shutdown(context=ctx)


def main() -> int:
    """Run the benchmarks and print the figures."""
    parser = argparse.ArgumentParser(description='bag benchmarks')
    parser.add_argument('--quick', action='store_true', help='shorter runs')
    args = parser.parse_args()
    env = ros_env()
    print('load average before: {:.2f} {:.2f} {:.2f} on {} cores'.format(
        *os.getloadavg(), os.cpu_count()))
    duration = 3.0 if args.quick else 5.0
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        bench_writer(tmp, 50_000 if args.quick else 200_000)
        bench_recording(tmp, env, duration, [1250.0, 1500.0, 1750.0, 2000.0, 2500.0, 3000.0])
        bench_replay(tmp, env, 3.0 if args.quick else 5.0)
    print('load average after: {:.2f} {:.2f} {:.2f}'.format(*os.getloadavg()))
    return 0


if __name__ == '__main__':
    sys.exit(main())
