"""QoS matching of recorder and player, remap parsing, the bag info text (no ROS graph)."""

from __future__ import annotations

from pathlib import Path

from gait_experiments.bag import BagError, BagWriter, format_info
from gait_experiments.bag.info import format_size
from gait_experiments.recorder import qos_from_rclpy, recorder_argv, subscription_qos
from gait_experiments.replay import parse_remaps, replay_qos
import pytest
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import QosDurability, QosReliability

RELIABLE_LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.TRANSIENT_LOCAL)
BEST_EFFORT = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)


def test_subscription_matches_every_publisher() -> None:
    """The rules of ros2 bag record: strongest QoS that every publisher can serve."""
    latched = subscription_qos([RELIABLE_LATCHED])
    assert latched.reliability == ReliabilityPolicy.RELIABLE
    assert latched.durability == DurabilityPolicy.TRANSIENT_LOCAL
    mixed = subscription_qos([RELIABLE_LATCHED, BEST_EFFORT])
    assert mixed.reliability == ReliabilityPolicy.BEST_EFFORT
    assert mixed.durability == DurabilityPolicy.VOLATILE


def test_rclpy_profile_converts_with_rmw_numbering() -> None:
    profile = QoSProfile(depth=7, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         deadline=Duration(seconds=1, nanoseconds=5))
    qos = qos_from_rclpy(profile)
    assert qos.depth == 7
    assert qos.reliability == QosReliability.RELIABLE
    assert qos.durability == QosDurability.TRANSIENT_LOCAL
    assert (qos.deadline.sec, qos.deadline.nsec) == (1, 5)


def test_player_qos_follows_the_recording() -> None:
    latched = replay_qos([qos_from_rclpy(RELIABLE_LATCHED)])
    assert latched.durability == DurabilityPolicy.TRANSIENT_LOCAL and latched.depth == 1
    assert latched.reliability == ReliabilityPolicy.RELIABLE
    lossy = replay_qos([qos_from_rclpy(BEST_EFFORT)])
    assert lossy.reliability == ReliabilityPolicy.BEST_EFFORT
    assert lossy.durability == DurabilityPolicy.VOLATILE and lossy.depth >= 10
    unknown = replay_qos([])
    assert unknown.reliability == ReliabilityPolicy.RELIABLE


def test_parse_remaps() -> None:
    assert parse_remaps(['/a:=/b', ' /c := /d ']) == {'/a': '/b', '/c': '/d'}
    for bad in ('/a', ':=/b', '/a:='):
        with pytest.raises(BagError, match='not of the form'):
            parse_remaps([bad])


def test_recorder_argv_names_the_parameters() -> None:
    args = recorder_argv('/tmp/x', topics=['/a', '/b'], max_split_duration=0.5)
    assert args[:3] == ['--ros-args', '-p', 'output:=/tmp/x']
    assert "topics:=['/a','/b']" in args and 'max_split_duration:=0.5' in args


def test_info_lists_files_topics_and_counts_like_ros2_bag_info(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'b'
    with BagWriter(bag_dir, max_split_duration=0.5) as bag:
        a = bag.add_topic('/a', 'std_msgs/msg/Empty')
        b = bag.add_topic('/b', 'std_msgs/msg/Empty')
        for k in range(10):
            bag.write(a if k % 3 else b, 1_000_000_000 * 10 + k * 100_000_000, b'\0\1\0\0')
    text = format_info(bag_dir)
    lines = text.splitlines()
    assert lines[0] == 'Files:             b_0.mcap'
    assert lines[1] == ' ' * 19 + 'b_1.mcap'
    assert 'Storage id:        mcap' in lines
    assert 'Duration:          0.900000000s' in lines
    assert 'Messages:          10' in lines
    assert 'Topic information: Topic: /a | Type: std_msgs/msg/Empty | Count: 6 | ' \
        'Serialization Format: cdr' in lines
    assert ' ' * 19 + 'Topic: /b | Type: std_msgs/msg/Empty | Count: 4 | ' \
        'Serialization Format: cdr' in lines
    assert any(line.startswith('Start:             ') and line.endswith('(10.000000000)')
               for line in lines)
    assert format_size(1536) == '1.5 KiB' and format_size(100) == '100.0 B'


def test_context_file_is_read_by_the_bounded_reader(tmp_path: Path) -> None:
    """A context file gets the robot files' limits: an alias bomb is refused at once."""
    from gait_experiments.recorder_node import load_context_file

    good = tmp_path / 'context.yaml'
    good.write_text('operator: ada\nrun: {speed: 2}\n', encoding='utf-8')
    assert load_context_file(good) == {'operator': 'ada', 'run': 'speed: 2\n'}
    bomb = tmp_path / 'bomb.yaml'
    bomb.write_text('a: &a [x, x, x, x, x, x, x, x, x]\n'
                    + ''.join(f'{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n'
                              for p, c in zip('abcdefgh', 'bcdefghi', strict=True)),
                    encoding='utf-8')
    with pytest.raises(BagError, match=r'context_file.*bomb\.yaml.*anchors'):
        load_context_file(bomb)
    duplicate = tmp_path / 'twice.yaml'
    duplicate.write_text('run: 1\nrun: 2\n', encoding='utf-8')
    with pytest.raises(BagError, match=r'twice\.yaml.*duplicate'):
        load_context_file(duplicate)
    listing = tmp_path / 'list.yaml'
    listing.write_text('- a\n', encoding='utf-8')
    with pytest.raises(BagError, match='must hold a YAML mapping'):
        load_context_file(listing)
