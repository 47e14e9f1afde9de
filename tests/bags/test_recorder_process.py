"""
The recorder node as a process: ``kill -9`` under 1 kHz traffic, then recovery; clean stop.

Traffic comes from ``python -m gait_experiments.traffic`` (another process): JointState
message ``k`` carries ``k`` in ``position[0]`` and its send deadline in ``header.stamp``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
import signal
import subprocess
import sys
import time

from gait_experiments.bag import BagReader, load_metadata
from gait_experiments.bag.mcap import scan_file
import pytest

# Timing-sensitive: these run one at a time on one worker (see conftest.py).
pytestmark = [pytest.mark.ros, pytest.mark.xdist_group('realtime')]
ROOT = Path(__file__).resolve().parents[2]


def gaitctl(*args: str) -> subprocess.CompletedProcess[str]:
    """Run the installed gaitctl and return its result."""
    exe = ROOT / 'ros2_ws' / 'install' / 'gait_bringup' / 'lib' / 'gait_bringup' / 'gaitctl'
    return subprocess.run([sys.executable, str(exe), *args], capture_output=True, text=True,
                          timeout=60, check=False)


def read_traffic(bag_dir: Path) -> tuple[list[int], list[int], list[str]]:
    """Return (k, header stamp ns, joint names of the first message) of the bag."""
    ks, stamps, names = [], [], []
    with BagReader(bag_dir) as bag:
        for message in bag.messages(['/traffic_0']):
            msg = bag.deserialize(message)
            ks.append(int(msg.position[0]))
            stamps.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
            names = names or list(msg.name)
    return ks, stamps, names


def test_kill_9_after_5_s_of_1_khz_then_recover(
        ros_process: Callable[..., object], spawn: Callable[..., object], tmp_path: Path,
        wait_until: Callable[..., None]) -> None:
    bag_dir = tmp_path / 'crash'
    recorder = ros_process('gait_experiments', 'recorder_node', '--ros-args', '-p',
                           f'output:={bag_dir}', '-p', "topics:=['/traffic_0']")
    traffic = spawn([sys.executable, '-m', 'gait_experiments.traffic', '--rate', '1000',
                     '--duration', '7', '--wait-subscribers', '1'])
    wait_until(lambda: 'traffic: started' in traffic.output(), 30, what='traffic start')
    started = time.monotonic()
    time.sleep(5.0)
    recorder.signal(signal.SIGKILL)
    killed_wall = time.time_ns()
    killed_after = time.monotonic() - started
    wait_until(lambda: not recorder.alive(), 5, what='recorder death')
    listed = load_metadata(bag_dir)['relative_file_paths']
    assert len(listed) >= 3  # closed 1 s files are listed even without recovery

    result = gaitctl('bag', 'recover', str(bag_dir))
    assert result.returncode == 0, result.stderr
    ks, stamps, names = read_traffic(bag_dir)
    seconds = len(ks) / 1000
    lost = (killed_wall - stamps[-1]) * 1e-6  # ms between the last kept message and the kill
    print(f'\nkill -9 after {killed_after:.2f} s: recovered {len(ks)} messages '
          f'({seconds:.3f} s), k {ks[0]}..{ks[-1]}, about {lost:.0f} ms lost at the tail; '
          f'{result.stdout.strip()}')
    assert seconds >= 4.0
    assert len(set(ks)) == len(ks), 'duplicated messages'
    assert ks == sorted(ks)
    assert names == [f'joint_{j}' for j in range(6)]
    # Intact content: each message's stamp is its send deadline, 1 ms per k.
    assert all(s - stamps[0] == pytest.approx((k - ks[0]) * 1_000_000, abs=2)
               for k, s in zip(ks, stamps, strict=True))
    assert all(scan_file(bag_dir / f).intact for f in load_metadata(bag_dir)[
        'relative_file_paths'])


def test_sigint_finishes_the_bag_with_latched_topic_qos(
        ros_process: Callable[..., object], spawn: Callable[..., object],
        rclpy_context: object, tmp_path: Path, wait_until: Callable[..., None]) -> None:
    import rclpy
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from trajectory_msgs.msg import JointTrajectory

    node = rclpy.create_node('latched_publisher', context=rclpy_context)
    latched = node.create_publisher(JointTrajectory, '/gait_planner/joint_trajectory',
                                    QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                               durability=DurabilityPolicy.TRANSIENT_LOCAL))
    latched.publish(JointTrajectory(joint_names=['a1', 'a2']))
    bag_dir = tmp_path / 'clean'
    recorder = ros_process('gait_experiments', 'recorder_node', '--ros-args', '-p',
                           f'output:={bag_dir}', '-p',
                           "topics:=['/traffic_0','/gait_planner/joint_trajectory']", '-p',
                           'max_split_duration:=0.5')
    wait_until(lambda: 'recording /gait_planner/joint_trajectory' in recorder.output(), 20,
               what='the recorder to find the latched topic')
    traffic = spawn([sys.executable, '-m', 'gait_experiments.traffic', '--rate', '200',
                     '--duration', '1.5', '--wait-subscribers', '1'])
    wait_until(lambda: 'published' in traffic.output(), 30, what='traffic end')
    recorder.signal(signal.SIGINT)
    wait_until(lambda: not recorder.alive(), 10, what='recorder exit')
    node.destroy_node()
    assert recorder.popen.returncode == 0, recorder.output()
    info = load_metadata(bag_dir)
    assert all(scan_file(bag_dir / f).intact for f in info['relative_file_paths'])
    ks, _, _ = read_traffic(bag_dir)
    assert ks == list(range(300))
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    traj = topics['/gait_planner/joint_trajectory']
    assert traj['message_count'] == 1  # the latched message, published before recording
    offered = traj['topic_metadata']['offered_qos_profiles']
    assert offered[0]['durability'] == 'transient_local'
    assert offered[0]['reliability'] == 'reliable'
    assert 'gait_suite/software_version' in info['custom_data']
    assert 'gait_suite/trajectory' in info['custom_data']
