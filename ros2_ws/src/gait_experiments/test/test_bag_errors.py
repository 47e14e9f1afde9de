"""Bad input and failures: clear messages, and what was recorded before is kept."""

from __future__ import annotations

import errno
from pathlib import Path
from typing import Any

from gait_experiments.bag import (
    BagError, BagReader, BagWriter, format_info, load_metadata, recover_bag)
from gait_experiments.bag import mcap as mcap_module
from gait_experiments.bag import metadata as metadata_module
from gait_experiments.bag.types import default_message, suite_typestore
import numpy as np
import pytest

STORE = suite_typestore()
T0 = 1_700_000_000_000_000_000


def joint_state(k: int) -> bytes:
    msg = default_message('sensor_msgs/msg/JointState', name=['a'],
                          position=np.array([float(k)]))
    return bytes(STORE.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))


def small_bag(path: Path, n: int = 100) -> None:
    with BagWriter(path) as bag:
        topic = bag.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
        for k in range(n):
            bag.write(topic, T0 + k * 1_000_000, joint_state(k))


def test_directory_that_is_not_a_bag(tmp_path: Path) -> None:
    (tmp_path / 'notes.txt').write_text('hello')
    with pytest.raises(BagError, match=r'is not a rosbag2 bag: it has no metadata\.yaml'):
        BagReader(tmp_path)
    with pytest.raises(BagError, match='not a directory'):
        format_info(tmp_path / 'notes.txt')
    with pytest.raises(BagError, match=r'holds no \.mcap file'):
        recover_bag(tmp_path)


def test_metadata_that_is_not_rosbag2(tmp_path: Path) -> None:
    (tmp_path / 'metadata.yaml').write_text('just: [a, list\n')
    with pytest.raises(BagError, match='cannot parse'):
        load_metadata(tmp_path)
    (tmp_path / 'metadata.yaml').write_text('other_tool: {}\n')
    with pytest.raises(BagError, match='no rosbag2_bagfile_information'):
        load_metadata(tmp_path)
    (tmp_path / 'metadata.yaml').write_text(
        'rosbag2_bagfile_information: {version: 12, storage_identifier: mcap, '
        'relative_file_paths: [], topics_with_message_count: []}\n')
    with pytest.raises(BagError, match='unsupported version 12'):
        load_metadata(tmp_path)


def test_corrupted_file_names_the_problem(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'bag'
    small_bag(bag_dir)
    (bag_dir / 'bag_0.mcap').write_bytes(b'this is not mcap at all' * 10)
    with pytest.raises(BagError, match=r"cannot open bag .*magic"):
        BagReader(bag_dir).open()
    report = recover_bag(bag_dir)
    assert report.dropped == ('bag_0.mcap',) and report.files == ()
    assert any('not an MCAP file' in p for p in report.problems)


def test_unknown_topic_and_type(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'bag'
    small_bag(bag_dir)
    with BagReader(bag_dir) as bag, pytest.raises(
            BagError, match=r"\['/nope'\] not in bag .*'/joint_states'"):
        list(bag.messages(['/nope']))
    with BagWriter(tmp_path / 'other') as bag, pytest.raises(
            BagError, match="unknown message type 'my_msgs/msg/Thing'"):
        bag.add_topic('/thing', 'my_msgs/msg/Thing')
    with BagWriter(tmp_path / 'third') as bag:
        bag.add_topic('/a', 'sensor_msgs/msg/JointState')
        with pytest.raises(BagError, match="recorded as 'sensor_msgs/msg/JointState'"):
            bag.add_topic('/a', 'nav_msgs/msg/Odometry')
        with pytest.raises(BagError, match='unknown topic id 7'):
            bag.write(7, T0, b'')


def test_refuses_to_overwrite_and_bad_settings(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'bag'
    small_bag(bag_dir)
    with pytest.raises(BagError, match='exists already'):
        BagWriter(bag_dir).open()
    with pytest.raises(BagError, match='max_split_duration must be > 0'):
        BagWriter(tmp_path / 'x', max_split_duration=0)
    assert load_metadata(bag_dir)['message_count'] == 100  # untouched


class _TinyDisk:
    """Files whose writes fail with ENOSPC once ``budget`` bytes are written in total."""

    def __init__(self, budget: int) -> None:
        self.budget = budget
        self.real_open = open

    def open(self, path: Any, mode: str = 'r', *args: Any, **kwargs: Any) -> Any:
        fh = self.real_open(path, mode, *args, **kwargs)
        if 'w' not in mode and 'x' not in mode:
            return fh
        disk = self
        real_write = fh.write

        class Limited:
            def __getattr__(self, name: str) -> Any:
                return getattr(fh, name)

            def __enter__(self) -> Limited:
                return self

            def __exit__(self, *exc: object) -> None:
                fh.close()

            def write(self, data: Any) -> int:
                if len(data) > disk.budget:
                    raise OSError(errno.ENOSPC, 'No space left on device')
                disk.budget -= len(data)
                return real_write(data)

        return Limited()


def test_disk_full_stops_with_a_clear_message_and_keeps_the_data(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    disk = _TinyDisk(budget=300_000)  # about 2.3 s of 1 kHz JointState
    monkeypatch.setattr(mcap_module, 'open', disk.open, raising=False)
    monkeypatch.setattr(metadata_module, 'open', disk.open, raising=False)
    bag_dir = tmp_path / 'bag'
    written = 0
    with BagWriter(bag_dir, max_split_duration=0.5, chunk_duration=0.05, fsync=False) as bag:
        topic = bag.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
        with pytest.raises(BagError, match='No space left on device') as failure:
            for k in range(10_000):
                bag.write(topic, T0 + k * 1_000_000, joint_state(k))
                written += 1
        assert 'are kept in' in str(failure.value)
        with pytest.raises(BagError, match='stopped after an error'):
            bag.write(topic, T0, joint_state(0))
    monkeypatch.undo()
    closed = load_metadata(bag_dir)['message_count']
    with BagReader(bag_dir) as reader:
        ks = [int(reader.deserialize(m).position[0]) for m in reader.messages()]
    assert ks == list(range(closed)) and closed >= 1000
    recover_bag(bag_dir)  # with space again: also the chunks of the interrupted file
    with BagReader(bag_dir) as reader:
        ks = [int(reader.deserialize(m).position[0]) for m in reader.messages()]
    assert ks == list(range(len(ks))) and closed <= len(ks) <= written
