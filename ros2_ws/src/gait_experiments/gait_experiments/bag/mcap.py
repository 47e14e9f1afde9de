"""
MCAP files for rosbag2: an append-only writer that survives ``kill -9``, and a tolerant scanner.

The writer keeps the file readable at every moment it is not inside a ``write()`` call:
schemas and channels go to the data section as soon as they are known, messages are grouped
in chunks (with a CRC-32 of their content) that are handed to the operating system as soon as
they close (by size or age), and the summary section and footer are written on ``close()``.
A process killed with ``kill -9`` therefore loses only the chunk being filled; the file's
tail is then incomplete (no footer), and :func:`scan_file` reads every complete record in it,
which :func:`rewrite_file` turns into a closed, indexed file again.

Records follow the MCAP specification (https://mcap.dev/spec), profile ``ros2``, as the
rosbag2 MCAP storage plugin writes and reads them.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
import os
from pathlib import Path
import struct
from typing import BinaryIO
import zlib

from .errors import BagError

__all__ = [
    'MAGIC',
    'McapChannel',
    'McapFileWriter',
    'McapScan',
    'McapSchema',
    'file_closed',
    'rewrite_file',
    'scan_file',
]

MAGIC = b'\x89MCAP0\r\n'
_OP_HEADER, _OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE = 0x01, 0x02, 0x03, 0x04, 0x05
_OP_CHUNK, _OP_MESSAGE_INDEX, _OP_CHUNK_INDEX = 0x06, 0x07, 0x08
_OP_STATISTICS, _OP_METADATA, _OP_METADATA_INDEX = 0x0B, 0x0C, 0x0D
_OP_SUMMARY_OFFSET, _OP_DATA_END = 0x0E, 0x0F
_MSG_HEAD = struct.Struct('<BQHIQQ')  # opcode, record length, channel, sequence, log, publish
_U16, _U32, _U64 = struct.Struct('<H'), struct.Struct('<I'), struct.Struct('<Q')


@dataclass(frozen=True)
class McapSchema:
    """A schema record: a message type and its definition."""

    id: int
    name: str
    encoding: str
    data: bytes


@dataclass(frozen=True)
class McapChannel:
    """A channel record: a topic, its schema, encoding and metadata (rosbag2: the QoS)."""

    id: int
    schema_id: int
    topic: str
    message_encoding: str
    metadata: tuple[tuple[str, str], ...] = ()


def _string(text: str) -> bytes:
    data = text.encode('utf-8')
    return _U32.pack(len(data)) + data


def _bytes(data: bytes) -> bytes:
    return _U32.pack(len(data)) + data


def _map(items: tuple[tuple[str, str], ...] | list[tuple[str, str]]) -> bytes:
    body = b''.join(_string(k) + _string(v) for k, v in items)
    return _U32.pack(len(body)) + body


def _record(op: int, body: bytes) -> bytes:
    return bytes((op,)) + _U64.pack(len(body)) + body


def _schema_record(schema: McapSchema) -> bytes:
    return _record(_OP_SCHEMA, _U16.pack(schema.id) + _string(schema.name)
                   + _string(schema.encoding) + _bytes(schema.data))


def _channel_record(channel: McapChannel) -> bytes:
    return _record(_OP_CHANNEL, _U16.pack(channel.id) + _U16.pack(channel.schema_id)
                   + _string(channel.topic) + _string(channel.message_encoding)
                   + _map(channel.metadata))


def _metadata_record(name: str, items: dict[str, str]) -> bytes:
    return _record(_OP_METADATA, _string(name) + _map(sorted(items.items())))


class McapFileWriter:
    """
    Write one MCAP file (profile ``ros2``) append-only, chunk by chunk.

    Use :meth:`add_schema` and :meth:`add_channel` before writing a channel's messages,
    :meth:`write` for each message, :meth:`flush` to close the pending chunk early (a timer
    does this, so that an idle topic's last messages reach the disk), and :meth:`close`.
    Every OS error surfaces as :class:`BagError` naming the file.
    """

    def __init__(self, path: Path, *, library: str = 'gait_experiments',
                 chunk_bytes: int = 1 << 20) -> None:
        """
        Create ``path`` (it must not exist) and write the magic and header.

        :param path: File to create.
        :param library: Writer name stored in the header.
        :param chunk_bytes: Close a chunk once it holds this many bytes.
        :raises BagError: When the file exists or cannot be created.
        """
        self.path = Path(path)
        self.chunk_bytes = int(chunk_bytes)
        try:
            self._fh: BinaryIO = open(self.path, 'xb')  # noqa: SIM115 (closed in close())
        except OSError as err:
            raise BagError(f'cannot create bag file {str(self.path)!r}: {err}.') from err
        self.schemas: dict[int, McapSchema] = {}
        self.channels: dict[int, McapChannel] = {}
        self.channel_counts: dict[int, int] = {}
        self.message_count = 0
        self.start_time: int | None = None
        self.end_time: int | None = None
        self._metadata: list[tuple[str, dict[str, str]]] = []
        self._chunk = bytearray()
        self._chunk_index: dict[int, list[tuple[int, int]]] = {}
        self._chunk_start = 0
        self._chunk_end = 0
        self._chunk_indexes: list[bytes] = []
        self._closed = False
        self._emit(MAGIC + _record(_OP_HEADER, _string('ros2') + _string(library)))

    @property
    def pending(self) -> int:
        """Return the number of bytes waiting in the pending chunk."""
        return len(self._chunk)

    # -- writing ---------------------------------------------------------------------------
    def _emit(self, data: bytes | bytearray) -> None:
        try:
            self._fh.write(data)
            self._fh.flush()
        except OSError as err:
            raise BagError(f'writing bag file {str(self.path)!r} failed: {err}.') from err

    def add_schema(self, schema: McapSchema) -> None:
        """Register a schema (written to the data section at once)."""
        self.flush()
        self.schemas[schema.id] = schema
        self._emit(_schema_record(schema))

    def add_channel(self, channel: McapChannel) -> None:
        """
        Register a channel (written to the data section at once).

        :raises BagError: When the channel's schema was not added first.
        """
        if channel.schema_id not in self.schemas:
            raise BagError(f'channel {channel.topic!r} names unknown schema id '
                           f'{channel.schema_id}; add the schema first.')
        self.flush()
        self.channels[channel.id] = channel
        self.channel_counts.setdefault(channel.id, 0)
        self._emit(_channel_record(channel))

    def add_metadata(self, name: str, items: dict[str, str]) -> None:
        """Add a metadata record; written to the data section on :meth:`close`."""
        self._metadata.append((name, dict(items)))

    def write(self, channel_id: int, timestamp: int, data: bytes | bytearray | memoryview,
              sequence: int = 0) -> None:
        """
        Append one serialized message to the pending chunk.

        :param channel_id: A channel added with :meth:`add_channel`.
        :param timestamp: Log (receive) time in nanoseconds since the epoch.
        :param data: The CDR bytes.
        :param sequence: Publisher sequence number, if known.
        :raises BagError: When the channel is unknown or writing fails.
        """
        if channel_id not in self.channel_counts:
            raise BagError(f'message for unknown channel id {channel_id} in {self.path.name}.')
        chunk = self._chunk
        if not chunk:
            self._chunk_start = self._chunk_end = timestamp
        elif timestamp < self._chunk_start:
            self._chunk_start = timestamp
        elif timestamp > self._chunk_end:
            self._chunk_end = timestamp
        self._chunk_index.setdefault(channel_id, []).append((timestamp, len(chunk)))
        chunk += _MSG_HEAD.pack(_OP_MESSAGE, 22 + len(data), channel_id, sequence & 0xFFFFFFFF,
                                timestamp, timestamp)
        chunk += data
        self.channel_counts[channel_id] += 1
        self.message_count += 1
        if self.start_time is None or timestamp < self.start_time:
            self.start_time = timestamp
        if self.end_time is None or timestamp > self.end_time:
            self.end_time = timestamp
        if len(chunk) >= self.chunk_bytes:
            self.flush()

    def flush(self) -> None:
        """Close the pending chunk (if any) and hand it and its indexes to the OS."""
        if not self._chunk:
            return
        content = bytes(self._chunk)
        head = (_U64.pack(self._chunk_start) + _U64.pack(self._chunk_end)
                + _U64.pack(len(content)) + _U32.pack(zlib.crc32(content)) + _string('')
                + _U64.pack(len(content)))
        chunk_record = _record(_OP_CHUNK, head + content)
        chunk_offset = self._fh.tell()
        indexes = bytearray()
        offsets: list[tuple[int, int]] = []
        base = chunk_offset + len(chunk_record)
        for cid, entries in self._chunk_index.items():
            offsets.append((cid, base + len(indexes)))
            body = b''.join(_U64.pack(t) + _U64.pack(o) for t, o in entries)
            indexes += _record(_OP_MESSAGE_INDEX, _U16.pack(cid) + _U32.pack(len(body)) + body)
        offset_map = b''.join(_U16.pack(c) + _U64.pack(o) for c, o in offsets)
        self._chunk_indexes.append(_record(_OP_CHUNK_INDEX, (
            _U64.pack(self._chunk_start) + _U64.pack(self._chunk_end) + _U64.pack(chunk_offset)
            + _U64.pack(len(chunk_record)) + _U32.pack(len(offset_map)) + offset_map
            + _U64.pack(len(indexes)) + _string('') + _U64.pack(len(content))
            + _U64.pack(len(content)))))
        self._chunk = bytearray()
        self._chunk_index = {}
        self._emit(chunk_record + bytes(indexes))

    def close(self, *, fsync: bool = True) -> None:
        """Flush, write the metadata records, the summary section and the footer; close."""
        if self._closed:
            return
        try:
            self.flush()
            out = bytearray()
            base = self._fh.tell()
            meta_index = bytearray()
            for name, items in self._metadata:
                rec = _metadata_record(name, items)
                meta_index += _record(_OP_METADATA_INDEX, _U64.pack(base + len(out))
                                      + _U64.pack(len(rec)) + _string(name))
                out += rec
            out += _record(_OP_DATA_END, _U32.pack(0))
            summary_start = base + len(out)
            groups: list[tuple[int, int, int]] = []

            def group(op: int, records: list[bytes] | bytes) -> None:
                data = b''.join(records) if isinstance(records, list) else records
                if data:
                    groups.append((op, base + len(out), len(data)))
                    out.extend(data)

            group(_OP_SCHEMA, [_schema_record(s) for s in self.schemas.values()])
            group(_OP_CHANNEL, [_channel_record(c) for c in self.channels.values()])
            group(_OP_CHUNK_INDEX, self._chunk_indexes)
            group(_OP_METADATA_INDEX, bytes(meta_index))
            counts = b''.join(_U16.pack(c) + _U64.pack(n)
                              for c, n in sorted(self.channel_counts.items()))
            group(_OP_STATISTICS, _record(_OP_STATISTICS, (
                _U64.pack(self.message_count) + _U16.pack(len(self.schemas))
                + _U32.pack(len(self.channels)) + _U32.pack(0) + _U32.pack(len(self._metadata))
                + _U32.pack(len(self._chunk_indexes)) + _U64.pack(self.start_time or 0)
                + _U64.pack(self.end_time or 0) + _U32.pack(len(counts)) + counts)))
            offsets_start = base + len(out)
            for op, start, length in groups:
                out += _record(_OP_SUMMARY_OFFSET, bytes((op,)) + _U64.pack(start)
                               + _U64.pack(length))
            out += _record(_OP_FOOTER, _U64.pack(summary_start) + _U64.pack(offsets_start)
                           + _U32.pack(0))
            out += MAGIC
            self._emit(out)
            if fsync:
                os.fsync(self._fh.fileno())
        except OSError as err:
            raise BagError(f'closing bag file {str(self.path)!r} failed: {err}.') from err
        finally:
            self._closed = True
            with contextlib.suppress(OSError):
                self._fh.close()

    def abort(self) -> None:
        """Close the file handle without writing the summary (the file stays recoverable)."""
        if not self._closed:
            self._closed = True
            with contextlib.suppress(OSError):
                self._fh.close()


@dataclass
class McapScan:
    """What a tolerant pass over an MCAP file found."""

    path: Path
    schemas: dict[int, McapSchema] = field(default_factory=dict)
    channels: dict[int, McapChannel] = field(default_factory=dict)
    #: ``(channel id, sequence, log time, data)`` of every intact message, in file order.
    messages: list[tuple[int, int, int, bytes]] = field(default_factory=list)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    #: True when the file ends with a valid footer and magic (it was closed).
    complete: bool = False
    #: Byte offset where reading stopped because the rest is missing or damaged (None: none).
    damaged_at: int | None = None
    problems: list[str] = field(default_factory=list)

    @property
    def intact(self) -> bool:
        """Return True when the file was closed and no record was damaged."""
        return self.complete and self.damaged_at is None and not self.problems


class _Cursor:
    def __init__(self, data: bytes | memoryview, pos: int = 0) -> None:
        self.data = data
        self.pos = pos

    def take(self, n: int) -> bytes:
        if self.pos + n > len(self.data):
            raise ValueError('record field runs past its end')
        out = bytes(self.data[self.pos:self.pos + n])
        self.pos += n
        return out

    def u16(self) -> int:
        return _U16.unpack(self.take(2))[0]

    def u32(self) -> int:
        return _U32.unpack(self.take(4))[0]

    def u64(self) -> int:
        return _U64.unpack(self.take(8))[0]

    def string(self) -> str:
        return self.take(self.u32()).decode('utf-8')

    def map(self) -> tuple[tuple[str, str], ...]:
        length = self.u32()
        end = self.pos + length
        items = []
        while self.pos < end:
            items.append((self.string(), self.string()))
        return tuple(items)


def _parse_records(data: bytes | memoryview, scan: McapScan, *, top: bool, base: int) -> int:
    """Parse records of ``data``; return the offset after the last complete record."""
    pos = 0
    size = len(data)
    while pos < size:
        if pos + 9 > size:
            return pos
        op = data[pos]
        length = _U64.unpack_from(data, pos + 1)[0]
        end = pos + 9 + length
        if end > size:
            return pos
        body = memoryview(data)[pos + 9:end]
        cur = _Cursor(body)
        try:
            if op == _OP_SCHEMA:
                sid = cur.u16()
                scan.schemas[sid] = McapSchema(sid, cur.string(), cur.string(),
                                               cur.take(cur.u32()))
            elif op == _OP_CHANNEL:
                cid = cur.u16()
                scan.channels[cid] = McapChannel(cid, cur.u16(), cur.string(), cur.string(),
                                                 cur.map())
            elif op == _OP_MESSAGE:
                cid, seq, log_time = cur.u16(), cur.u32(), cur.u64()
                cur.u64()
                scan.messages.append((cid, seq, log_time, bytes(body[cur.pos:])))
            elif op == _OP_CHUNK and top:
                cur.u64()
                cur.u64()
                raw_size, crc, compression = cur.u64(), cur.u32(), cur.string()
                content = cur.take(cur.u64())
                if compression:
                    raise ValueError(f'compressed chunks ({compression!r}) are not supported')
                if len(content) != raw_size or (crc and zlib.crc32(content) != crc):
                    raise ValueError('chunk checksum mismatch')
                kept = len(scan.messages)
                inner = _parse_records(content, scan, top=False, base=base + pos)
                if inner != len(content):
                    del scan.messages[kept:]
                    raise ValueError('chunk content is cut short')
            elif op == _OP_METADATA:
                name = cur.string()
                scan.metadata[name] = dict(cur.map())
            elif op == _OP_DATA_END and top:
                return end
        except (ValueError, UnicodeDecodeError, struct.error) as err:
            scan.problems.append(f'damaged record (opcode 0x{op:02x}) at byte {base + pos}: '
                                 f'{err}')
            if scan.damaged_at is None:
                scan.damaged_at = base + pos
        pos = end
    return pos


#: Bytes at the end of a closed MCAP file: the footer record (29 bytes), then the magic.
_TAIL = 29 + 8


def _ends_closed(tail: bytes, size: int) -> bool:
    """Return True when a file of ``size`` bytes ending in ``tail`` has footer and magic."""
    return size >= 8 + _TAIL and len(tail) >= _TAIL and tail.endswith(MAGIC) \
        and tail[-_TAIL] == _OP_FOOTER


def file_closed(path: Path) -> bool:
    """
    Return True when the MCAP file at ``path`` was closed (it ends with footer and magic).

    Reads only the last bytes: a recorder killed while writing leaves a file without them.

    :raises BagError: When the file cannot be read.
    """
    try:
        with Path(path).open('rb') as fh:
            size = fh.seek(0, 2)
            fh.seek(max(0, size - _TAIL))
            tail = fh.read()
    except OSError as err:
        raise BagError(f'cannot read bag file {str(path)!r}: {err}.') from err
    return _ends_closed(tail, size)


def scan_file(path: Path) -> McapScan:
    """
    Read every intact record of an MCAP file, tolerating a missing or damaged tail.

    :param path: The ``.mcap`` file.
    :returns: An :class:`McapScan`; ``complete`` tells whether the file was closed.
    :raises BagError: When the file cannot be read or is not an MCAP file at all.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise BagError(f'cannot read bag file {str(path)!r}: {err}.') from err
    if not data.startswith(MAGIC):
        raise BagError(f'{str(path)!r} is not an MCAP file (bad magic {data[:8]!r}).')
    scan = McapScan(path)
    scan.complete = _ends_closed(data[-_TAIL:], len(data))
    stop = _parse_records(memoryview(data)[8:], scan, top=True, base=8) + 8
    if not scan.complete:
        if stop < len(data):
            scan.damaged_at = scan.damaged_at if scan.damaged_at is not None else stop
            scan.problems.append(f'file ends inside a record at byte {stop} of {len(data)} '
                                 '(not closed: the writer was interrupted)')
        else:
            scan.problems.append('file has no summary and footer (the writer was interrupted)')
    return scan


def rewrite_file(scan: McapScan, target: Path, *, library: str = 'gait_experiments') -> int:
    """
    Write the intact content of ``scan`` as a new, closed and indexed MCAP file.

    Messages are written in log-time order, keeping their channel ids and sequence numbers.

    :returns: The number of messages written.
    :raises BagError: When the target cannot be written.
    """
    writer = McapFileWriter(Path(target), library=library)
    try:
        used = {c.schema_id for c in scan.channels.values()}
        for schema in scan.schemas.values():
            if schema.id in used:
                writer.add_schema(schema)
        for channel in scan.channels.values():
            if channel.schema_id in scan.schemas:
                writer.add_channel(channel)
        count = 0
        for cid, seq, log_time, data in sorted(scan.messages, key=lambda m: m[2]):
            if cid in writer.channel_counts:
                writer.write(cid, log_time, data, seq)
                count += 1
        for name, items in scan.metadata.items():
            writer.add_metadata(name, items)
        writer.close()
    except BaseException:
        writer.abort()
        raise
    return count
