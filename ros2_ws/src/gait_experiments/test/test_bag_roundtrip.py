"""Round trips through the bag writer: every topic reads back, metadata is rosbag2 v9."""

from __future__ import annotations

import json
from pathlib import Path

from gait_experiments.bag import (
    BagReader, BagWriter, default_message, load_metadata, REQUIRED_KEYS)
from gait_experiments.bag.mcap import scan_file
from gait_experiments.bag.types import interface_msg_dirs, suite_typestore
import numpy as np
import pytest
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability
from rosbags.interfaces import QosTime
from rosbags.rosbag2 import Reader
import yaml

STORE = suite_typestore()
T = STORE.types
INF = QosTime(9223372036, 854775807)


def qos(reliability: QosReliability, durability: QosDurability, depth: int) -> Qos:
    return Qos(QosHistory.KEEP_LAST, depth, reliability, durability, INF, INF,
               QosLiveliness.AUTOMATIC, INF, False)


def header(k: int) -> object:
    return T['std_msgs/msg/Header'](T['builtin_interfaces/msg/Time'](100 + k, 7 * k), 'odom')


def sample_messages(k: int) -> dict[str, tuple[str, object]]:
    """One message per suite topic, with content depending on ``k``."""
    pose = T['geometry_msgs/msg/Pose'](T['geometry_msgs/msg/Point'](0.1 * k, -0.2 * k, 0.0),
                                       T['geometry_msgs/msg/Quaternion'](0.0, 0.0, 0.0, 1.0))
    cov = np.zeros(36)
    odom = T['nav_msgs/msg/Odometry'](
        header(k), 'base_link', T['geometry_msgs/msg/PoseWithCovariance'](pose, cov),
        T['geometry_msgs/msg/TwistWithCovariance'](T['geometry_msgs/msg/Twist'](
            T['geometry_msgs/msg/Vector3'](k, 0.0, 0.0),
            T['geometry_msgs/msg/Vector3'](0.0, 0.0, -k)), cov))
    js = T['sensor_msgs/msg/JointState'](header(k), ['a1', 'a2'], np.array([k, -k], float),
                                         np.array([0.5, 0.25]), np.array([], float))
    point = T['trajectory_msgs/msg/JointTrajectoryPoint'](
        np.array([0.0, 1.0]), np.array([], float), np.array([], float), np.array([], float),
        T['builtin_interfaces/msg/Duration'](k, 0))
    traj = T['trajectory_msgs/msg/JointTrajectory'](header(k), ['a1', 'a2'], [point])
    stamped = T['geometry_msgs/msg/PoseStamped'](header(k), pose)
    path = T['nav_msgs/msg/Path'](header(k), [stamped])
    state = default_message('gait_interfaces/msg/ExecutorState', header=header(k), mode=1,
                            mode_name='running', trajectory_id=f'traj-{k}', progress=k / 10,
                            rate_hz=200.0, ticks=k, lateness_p50=1e-4)
    pred = default_message('gait_interfaces/msg/GaitPrediction',
                           fiber_coordinates=['x', 'y', 'theta'],
                           net_displacement_per_cycle=np.array([0.0, 0.0, 0.1]),
                           net_displacement=np.array([0.0, 0.0, 0.3]), gait_type='kinematic')
    diag = T['diagnostic_msgs/msg/DiagnosticArray'](header(k), [
        T['diagnostic_msgs/msg/DiagnosticStatus'](0, 'bridge', f'ok {k}', 'hw', [
            T['diagnostic_msgs/msg/KeyValue']('k', str(k))])])
    return {
        '/joint_commands': ('sensor_msgs/msg/JointState', js),
        '/joint_states': ('sensor_msgs/msg/JointState', js),
        '/odom': ('nav_msgs/msg/Odometry', odom),
        '/gait_planner/joint_trajectory': ('trajectory_msgs/msg/JointTrajectory', traj),
        '/gait_planner/predicted_path': ('nav_msgs/msg/Path', path),
        '/gait_planner/prediction': ('gait_interfaces/msg/GaitPrediction', pred),
        '/gait_executor/state': ('gait_interfaces/msg/ExecutorState', state),
        '/diagnostics': ('diagnostic_msgs/msg/DiagnosticArray', diag),
    }


QOS = {
    '/gait_planner/joint_trajectory': qos(QosReliability.RELIABLE,
                                          QosDurability.TRANSIENT_LOCAL, 1),
    '/joint_states': qos(QosReliability.BEST_EFFORT, QosDurability.VOLATILE, 10)}
T0 = 1_700_000_000_000_000_000


def write_bag(path: Path, n: int = 120, step_ns: int = 25_000_000,
              split: float = 1.0) -> list[tuple[str, int, bytes]]:
    """Write ``n`` rounds of every topic, ``step_ns`` apart; return what was written."""
    written = []
    with BagWriter(path, max_split_duration=split,
                   custom_data={'gait_suite/gait_request': 'cycles: 3\n'}) as bag:
        ids = {}
        for topic, (msgtype, _) in sample_messages(0).items():
            ids[topic] = bag.add_topic(topic, msgtype,
                                       offered_qos_profiles=[QOS[topic]] if topic in QOS
                                       else [])
        for k in range(n):
            for j, (topic, (msgtype, msg)) in enumerate(sample_messages(k).items()):
                data = bytes(STORE.serialize_cdr(msg, msgtype))
                stamp = T0 + k * step_ns + j * 1000
                bag.write(ids[topic], stamp, data)
                written.append((topic, stamp, data))
    return written


def test_every_topic_reads_back_with_same_bytes_and_timestamps(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'bag'
    written = write_bag(bag_dir)
    # The rosbags reader is an independent MCAP implementation.
    with Reader(bag_dir) as reader:
        read = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    assert sorted(read, key=lambda m: m[1]) == sorted(written, key=lambda m: m[1])
    with BagReader(bag_dir) as bag:
        assert bag.message_count == len(written)
        decoded = [bag.deserialize(m) for m in bag.messages(['/gait_executor/state'])]
    assert [d.trajectory_id for d in decoded] == [f'traj-{k}' for k in range(120)]
    assert [d.ticks for d in decoded] == list(range(120))


def test_metadata_is_rosbag2_v9(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'bag'
    written = write_bag(bag_dir, n=120, step_ns=25_000_000, split=1.0)
    raw = yaml.safe_load((bag_dir / 'metadata.yaml').read_text())
    info = raw['rosbag2_bagfile_information']
    assert set(REQUIRED_KEYS) <= set(info)
    assert info['version'] == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['ros_distro'] == 'jazzy'
    assert info['message_count'] == len(written)
    stamps = [s for _, s, _ in written]
    assert info['starting_time']['nanoseconds_since_epoch'] == min(stamps)
    assert info['duration']['nanoseconds'] == max(stamps) - min(stamps)
    # 120 rounds 25 ms apart span 2.975 s: three files of at most 1 s each.
    assert info['relative_file_paths'] == ['bag_0.mcap', 'bag_1.mcap', 'bag_2.mcap']
    assert [f['path'] for f in info['files']] == info['relative_file_paths']
    assert sum(f['message_count'] for f in info['files']) == len(written)
    assert all(f['duration']['nanoseconds'] < 1_000_000_000 for f in info['files'])
    assert all((bag_dir / p).is_file() for p in info['relative_file_paths'])
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    assert set(topics) == set(sample_messages(0))
    assert all(t['message_count'] == 120 for t in topics.values())
    traj = topics['/gait_planner/joint_trajectory']['topic_metadata']
    assert traj['offered_qos_profiles'][0]['reliability'] == 'reliable'
    assert traj['offered_qos_profiles'][0]['durability'] == 'transient_local'
    assert traj['offered_qos_profiles'][0]['depth'] == 1
    assert traj['offered_qos_profiles'][0]['deadline'] == {'sec': 9223372036,
                                                           'nsec': 854775807}
    assert topics['/joint_states']['topic_metadata']['offered_qos_profiles'][0][
        'reliability'] == 'best_effort'
    assert all(t['topic_metadata']['type_description_hash'].startswith('RIHS01_')
               for t in topics.values())
    assert info['custom_data'] == {'gait_suite/gait_request': 'cycles: 3\n'}
    assert load_metadata(bag_dir)['version'] == 9


def test_type_hashes_match_rosidl(tmp_path: Path) -> None:
    """The hash stored for the suite's own message equals the one rosidl generated."""
    bag_dir = tmp_path / 'bag'
    write_bag(bag_dir, n=2)
    dirs = interface_msg_dirs()
    generated = dirs[0] / 'ExecutorState.json'
    if not generated.is_file():
        pytest.skip('gait_interfaces is not built (no rosidl type description)')
    expected = json.loads(generated.read_text())['type_hashes'][0]['hash_string']
    with BagReader(bag_dir) as bag:
        assert bag.topics()['/gait_executor/state'].type_description_hash == expected


def test_mcap_channels_carry_qos_and_hash_like_rosbag2(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'bag'
    write_bag(bag_dir, n=2)
    scan = scan_file(bag_dir / 'bag_0.mcap')
    assert scan.intact
    channel = next(c for c in scan.channels.values()
                   if c.topic == '/gait_planner/joint_trajectory')
    meta = dict(channel.metadata)
    assert yaml.safe_load(meta['offered_qos_profiles'])[0]['durability'] == 'transient_local'
    assert meta['topic_type_hash'].startswith('RIHS01_')
    assert scan.schemas[channel.schema_id].encoding == 'ros2msg'
    assert 'JointTrajectoryPoint[] points' in scan.schemas[channel.schema_id].data.decode()
    # Like rosbag2's MCAP plugin, each file carries the bag metadata in a 'rosbag2' record.
    embedded = yaml.safe_load(scan.metadata['rosbag2']['serialized_metadata'])
    assert embedded['version'] == 9 and embedded['relative_file_paths'] == ['bag_0.mcap']


def test_split_duration_bounds_every_file(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'bag'
    write_bag(bag_dir, n=50, step_ns=10_000_000, split=0.1)  # 0.49 s in 0.1 s files
    info = load_metadata(bag_dir)
    assert len(info['files']) == 5
    assert all(f['duration']['nanoseconds'] < 100_000_000 for f in info['files'])
