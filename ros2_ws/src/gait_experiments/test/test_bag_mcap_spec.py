"""
The MCAP files follow the specification (https://mcap.dev/spec) in what indexed readers use.

``ros2 bag play`` reads MCAP through the summary section: footer, summary offsets, chunk
indexes and message indexes. The rosbags reader used elsewhere scans chunks and ignores the
message indexes, so this test walks those structures with its own minimal parser, written
from the specification, and checks that every index entry points at the right message.
"""

from __future__ import annotations

from pathlib import Path
import struct

from gait_experiments.bag import BagWriter

MAGIC = b'\x89MCAP0\r\n'


def u16(b: bytes, o: int) -> int:
    return struct.unpack_from('<H', b, o)[0]


def u32(b: bytes, o: int) -> int:
    return struct.unpack_from('<I', b, o)[0]


def u64(b: bytes, o: int) -> int:
    return struct.unpack_from('<Q', b, o)[0]


def records(data: bytes, start: int, end: int) -> list[tuple[int, int, bytes]]:
    """Return (offset, opcode, body) of the records in data[start:end]."""
    out, pos = [], start
    while pos < end:
        op, length = data[pos], u64(data, pos + 1)
        out.append((pos, op, data[pos + 9:pos + 9 + length]))
        pos += 9 + length
    assert pos == end
    return out


def test_summary_and_indexes_point_at_the_messages(tmp_path: Path) -> None:
    bag_dir = tmp_path / 'spec'
    stamps = {}
    with BagWriter(bag_dir, max_split_duration=10.0, chunk_duration=0.01) as bag:
        a = bag.add_topic('/a', 'std_msgs/msg/String')
        b = bag.add_topic('/b', 'std_msgs/msg/String')
        for k in range(300):
            topic = a if k % 3 else b
            payload = b'\x00\x01\x00\x00' + struct.pack('<I', 5) + f'm{k:03d}'.encode() + b'\0'
            bag.write(topic, 10_000_000_000 + k * 1_000_000, payload)
            stamps[10_000_000_000 + k * 1_000_000] = (topic, payload)
    data = (bag_dir / 'spec_0.mcap').read_bytes()
    assert data[:8] == MAGIC and data[-8:] == MAGIC
    footer = data[-8 - 29:-8]
    assert footer[0] == 0x02 and u64(footer, 1) == 20
    summary_start, offsets_start = u64(footer, 9), u64(footer, 17)
    groups = {}
    for _, op, body in records(data, offsets_start, len(data) - 8 - 29):
        assert op == 0x0E
        groups[body[0]] = (u64(body, 1), u64(body, 9))
    assert {0x03, 0x04, 0x08, 0x0B} <= set(groups)
    for opcode, (start, length) in groups.items():
        assert summary_start <= start < offsets_start
        assert {op for _, op, _ in records(data, start, start + length)} == {opcode}
    stats_start, stats_len = groups[0x0B]
    stats = records(data, stats_start, stats_start + stats_len)[0][2]
    assert u64(stats, 0) == 300 and u64(stats, 26) == 10_000_000_000
    seen = 0
    chunk_start, chunk_len = groups[0x08]
    for _, _, index in records(data, chunk_start, chunk_start + chunk_len):
        start_t, end_t, offset, length = (u64(index, 0), u64(index, 8), u64(index, 16),
                                          u64(index, 24))
        assert data[offset] == 0x06 and 9 + u64(data, offset + 1) == length
        chunk = data[offset + 9:offset + length]
        assert (u64(chunk, 0), u64(chunk, 8)) == (start_t, end_t)
        compression_len = u32(chunk, 28)
        content = chunk[32 + compression_len + 8:]
        assert len(content) == u64(chunk, 16)
        map_len = u32(index, 32)
        for i in range(0, map_len, 10):
            channel, index_offset = u16(index, 36 + i), u64(index, 38 + i)
            assert data[index_offset] == 0x07
            body = data[index_offset + 9:index_offset + 9 + u64(data, index_offset + 1)]
            assert u16(body, 0) == channel
            for j in range(0, u32(body, 2), 16):
                log_time, rel = u64(body, 6 + j), u64(body, 14 + j)
                assert content[rel] == 0x05
                message = content[rel + 9:rel + 9 + u64(content, rel + 1)]
                assert u16(message, 0) == channel and u64(message, 6) == log_time
                assert (channel, message[22:]) == stamps[log_time]
                assert start_t <= log_time <= end_t
                seen += 1
    assert seen == 300
