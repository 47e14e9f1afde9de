"""Recovery after an interrupted recording: truncated, unclosed and corrupted files."""

from __future__ import annotations

from pathlib import Path

from gait_experiments.bag import (
    BagError, BagReader, BagWriter, format_info, load_metadata, recover_bag)
from gait_experiments.bag.mcap import scan_file
from gait_experiments.bag.types import default_message, suite_typestore
import numpy as np
import pytest

STORE = suite_typestore()
T0 = 1_700_000_000_000_000_000
STEP = 1_000_000  # 1 kHz


def joint_state(k: int) -> bytes:
    msg = default_message('sensor_msgs/msg/JointState', name=['a', 'b'],
                          position=np.array([float(k), -1.0]))
    return bytes(STORE.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))


def record_without_close(path: Path, n: int, split: float = 0.5,
                         custom_data: dict[str, str] | None = None) -> BagWriter:
    """Write ``n`` messages and abandon the writer as ``kill -9`` would (no close)."""
    bag = BagWriter(path, max_split_duration=split, chunk_duration=0.05, fsync=False,
                    custom_data=custom_data).open()
    topic = bag.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
    for k in range(n):
        bag.write(topic, T0 + k * STEP, joint_state(k))
    return bag


def read_ks(path: Path) -> list[int]:
    with BagReader(path) as bag:
        return [int(bag.deserialize(m).position[0]) for m in bag.messages()]


def test_killed_writer_keeps_closed_files_and_recover_salvages_the_last(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'bag'
    record_without_close(bag_dir, 1730)  # files of 0.5 s: three closed, a fourth open
    listed = load_metadata(bag_dir)['relative_file_paths']
    assert listed == ['bag_0.mcap', 'bag_1.mcap', 'bag_2.mcap']
    assert read_ks(bag_dir) == list(range(1500))  # readable before recovery
    # bag info says the bag was not closed, and why (the writer's marks: listed, footer).
    warning = format_info(bag_dir).splitlines()[-1]
    assert warning.startswith('Warning:           not closed cleanly')
    assert 'bag_3.mcap is not in metadata.yaml and has no MCAP footer' in warning
    assert f'gaitctl bag recover {bag_dir}' in warning
    damaged = (bag_dir / 'bag_3.mcap').read_bytes()
    report = recover_bag(bag_dir)
    assert report.repaired == ('bag_3.mcap',)
    # The damaged original stays beside the repaired file, byte for byte.
    assert (bag_dir / 'bag_3.mcap.damaged').read_bytes() == damaged
    assert 'the damaged original is kept as bag_3.mcap.damaged' in report.summary()
    assert 'Warning' not in format_info(bag_dir)
    ks = read_ks(bag_dir)
    # Chunks close every 50 ms of message time: at most the pending chunk is lost.
    assert 1700 <= len(ks) <= 1730
    assert ks == list(range(len(ks)))
    assert load_metadata(bag_dir)['message_count'] == len(ks)


@pytest.mark.parametrize('fraction', [0.13, 0.5, 0.91])
def test_truncated_file_recovers_an_intact_prefix(tmp_path: Path, fraction: float) -> None:
    bag_dir = tmp_path / 'bag'
    with BagWriter(bag_dir, max_split_duration=10.0, chunk_duration=0.02) as bag:
        topic = bag.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
        for k in range(800):
            bag.write(topic, T0 + k * STEP, joint_state(k))
    file = bag_dir / 'bag_0.mcap'
    data = file.read_bytes()
    assert 'Warning' not in format_info(bag_dir)  # closed cleanly
    file.write_bytes(data[:int(len(data) * fraction)])
    with pytest.raises(BagError, match='recover'):
        read_ks(bag_dir)
    assert format_info(bag_dir).splitlines()[-1].endswith(
        f'bag_0.mcap has no MCAP footer; run "gaitctl bag recover {bag_dir}"')
    recover_bag(bag_dir)
    assert (bag_dir / 'bag_0.mcap.damaged').read_bytes() == data[:int(len(data) * fraction)]
    ks = read_ks(bag_dir)
    assert ks == list(range(len(ks)))  # a prefix: intact, ordered, none duplicated
    # 20 ms chunks of 20 messages: the loss is the cut plus less than one chunk.
    assert len(ks) >= int(800 * fraction) - 60
    assert scan_file(file).intact


def test_corrupted_chunk_is_dropped_and_the_rest_kept(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'bag'
    with BagWriter(bag_dir, max_split_duration=10.0, chunk_duration=0.1) as bag:
        topic = bag.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
        for k in range(500):
            bag.write(topic, T0 + k * STEP, joint_state(k))
    file = bag_dir / 'bag_0.mcap'
    data = bytearray(file.read_bytes())
    where = data.find(joint_state(250)[4:])  # inside the third chunk (200..299)
    data[where + 10] ^= 0xFF
    file.write_bytes(bytes(data))
    with pytest.raises(BagError, match='corrupted'):
        read_ks(bag_dir)
    report = recover_bag(bag_dir)
    assert any('checksum' in p for p in report.problems)
    assert read_ks(bag_dir) == [*range(200), *range(300, 500)]


def test_recover_is_idempotent_and_keeps_custom_data(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'bag'
    record_without_close(bag_dir, 700, custom_data={'gait_suite/software': 'x'})
    first = recover_bag(bag_dir)
    second = recover_bag(bag_dir)
    assert second.repaired == ()
    assert sorted(p.name for p in bag_dir.glob('*.damaged*')) == ['bag_1.mcap.damaged']
    assert second.message_count == first.message_count
    assert load_metadata(bag_dir)['custom_data']['gait_suite/software'] == 'x'


def test_recover_without_metadata(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'bag'
    record_without_close(bag_dir, 600, custom_data={'gait_suite/software': 'y'})
    (bag_dir / 'metadata.yaml').unlink()
    with pytest.raises(BagError, match=r'no metadata\.yaml'):
        read_ks(bag_dir)
    recover_bag(bag_dir)
    ks = read_ks(bag_dir)
    assert ks == list(range(len(ks))) and len(ks) >= 550
    # Without metadata.yaml the context comes from the record every closed file carries.
    assert load_metadata(bag_dir)['custom_data'] == {'gait_suite/software': 'y'}
