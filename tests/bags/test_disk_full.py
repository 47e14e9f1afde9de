"""
A real full disk: a 256 KiB tmpfs (mounted when the tests run as root; skipped otherwise).

The writer, and the recorder node, stop with a message naming the cause; the files closed
before stay readable, and recovery adds the chunks of the interrupted file.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
import os
from pathlib import Path
import shutil
import subprocess
import sys
from typing import Any

from gait_experiments.bag import (
    BagError, BagReader, BagWriter, default_message, load_metadata, recover_bag,
    suite_typestore)
import numpy as np
import pytest

T0 = 1_700_000_000_000_000_000


@pytest.fixture
def tiny_disk(tmp_path: Path) -> Iterator[Path]:
    """Mount a 256 KiB tmpfs for the test and unmount it afterwards."""
    mount = tmp_path / 'tiny'
    mount.mkdir()
    if os.geteuid() != 0 or shutil.which('mount') is None:
        pytest.skip('mounting a tmpfs needs root')
    result = subprocess.run(['mount', '-t', 'tmpfs', '-o', 'size=256k', 'tmpfs', str(mount)],
                            capture_output=True, text=True, check=False)
    if result.returncode != 0:
        pytest.skip(f'cannot mount a tmpfs here: {result.stderr.strip()}')
    try:
        yield mount
    finally:
        subprocess.run(['umount', '-l', str(mount)], check=False)


def keep(bag: Path, target: Path) -> Path:
    """Copy a bag off the tiny disk (to read and recover it with space)."""
    shutil.copytree(bag, target)
    return target


def read_ks(bag: Path) -> list[int]:
    with BagReader(bag) as reader:
        return [int(reader.deserialize(m).position[0]) for m in reader.messages()]


def test_writer_on_a_full_tmpfs(tiny_disk: Path, tmp_path: Path) -> None:
    store = suite_typestore()
    bag_dir = tiny_disk / 'bag'
    written = 0
    with BagWriter(bag_dir, max_split_duration=0.25, chunk_duration=0.05) as bag:
        topic = bag.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
        with pytest.raises(BagError, match='No space left on device') as failure:
            for k in range(100_000):
                msg = default_message('sensor_msgs/msg/JointState', name=['a', 'b'],
                                      position=np.array([float(k), 0.0]))
                bag.write(topic, T0 + k * 1_000_000, store.serialize_cdr(msg, msg.__msgtype__))
                written += 1
    assert 'are kept in' in str(failure.value)
    copy = keep(bag_dir, tmp_path / 'copy')
    closed = load_metadata(copy)['message_count']
    assert closed > 0 and read_ks(copy) == list(range(closed))
    recover_bag(copy)
    ks = read_ks(copy)
    assert ks == list(range(len(ks))) and closed <= len(ks) <= written


@pytest.mark.ros
def test_recorder_node_on_a_full_tmpfs(tiny_disk: Path, tmp_path: Path,
                                       ros_process: Callable[..., Any],
                                       spawn: Callable[..., Any],
                                       wait_until: Callable[..., None]) -> None:
    bag_dir = tiny_disk / 'rec'
    recorder = ros_process('gait_experiments', 'recorder_node', '--ros-args', '-p',
                           f'output:={bag_dir}', '-p', "topics:=['/traffic_0']", '-p',
                           'max_split_duration:=0.25')
    spawn([sys.executable, '-m', 'gait_experiments.traffic', '--rate', '1000', '--duration',
           '10', '--wait-subscribers', '1'])
    wait_until(lambda: not recorder.alive(), 30, what='the recorder to stop on a full disk')
    assert recorder.popen.returncode == 1
    assert 'No space left on device' in recorder.output()
    copy = keep(bag_dir, tmp_path / 'copy')
    closed = load_metadata(copy)['message_count']
    assert closed > 0
    recover_bag(copy)
    ks = []
    with BagReader(copy) as reader:
        ks = [int(reader.deserialize(m).position[0]) for m in reader.messages()]
    assert len(set(ks)) == len(ks) >= closed
