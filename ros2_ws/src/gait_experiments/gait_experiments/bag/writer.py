"""
Crash-safe rosbag2 writer: MCAP storage, metadata version 9, split files of bounded duration.

A bag directory ``NAME/`` holds ``NAME_0.mcap``, ``NAME_1.mcap``, ... and ``metadata.yaml``.
Each file covers at most ``max_split_duration`` seconds of receive time. ``metadata.yaml`` is
written when the bag opens and rewritten (atomically) every time a file closes, so after a
``kill -9`` the metadata lists every closed file and only the file being written is
incomplete; :func:`gait_experiments.bag.recover.recover_bag` repairs that file and the metadata.
Chunks are handed to the OS at least every ``chunk_duration`` seconds (see
:meth:`BagWriter.tick`), so what a killed process loses is that much, not a whole split.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
import contextlib
from pathlib import Path
import time
from types import TracebackType

from rosbags.interfaces import Qos
from rosbags.typesys.store import Typestore
import yaml

from .errors import BagError
from .mcap import McapChannel, McapFileWriter, McapSchema
from .metadata import build_metadata, FileInfo, qos_to_yaml, TopicInfo, write_metadata
from .types import message_definition, suite_typestore

__all__ = ['CUSTOM_DATA_RECORD', 'BagWriter']

#: Name of the MCAP metadata record that carries the bag's custom_data in every file.
CUSTOM_DATA_RECORD = 'gait_suite_custom_data'


class BagWriter:
    """
    Write a rosbag2 bag (v9, MCAP) split into files of bounded duration; a context manager.

    Usage::

        with BagWriter(path, max_split_duration=1.0) as bag:
            topic = bag.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
            bag.write(topic, time.time_ns(), cdr_bytes)
    """

    def __init__(self, path: Path | str, *, max_split_duration: float = 1.0,
                 chunk_duration: float = 0.1, chunk_bytes: int = 1 << 20,
                 custom_data: Mapping[str, str] | None = None,
                 typestore: Typestore | None = None, fsync: bool = True) -> None:
        """
        Prepare a writer (nothing is created before :meth:`open`).

        :param path: Bag directory to create; it must not exist or be empty.
        :param max_split_duration: Longest receive-time span of one file, seconds (> 0).
        :param chunk_duration: Longest time a message waits in memory, seconds (> 0).
        :param chunk_bytes: Close a chunk once it holds this many bytes.
        :param custom_data: Experiment context stored as the metadata's custom_data.
        :param typestore: Type store for message definitions (default: suite types).
        :param fsync: Sync each file to the disk when it closes.
        :raises BagError: When a duration is not positive.
        """
        if not max_split_duration > 0:
            raise BagError(f'max_split_duration must be > 0 s, got {max_split_duration!r}.')
        if not chunk_duration > 0:
            raise BagError(f'chunk_duration must be > 0 s, got {chunk_duration!r}.')
        self.path = Path(path)
        self.split_ns = int(max_split_duration * 1e9)
        self.chunk_ns = int(chunk_duration * 1e9)
        self.chunk_bytes = int(chunk_bytes)
        self.fsync = fsync
        self.custom_data: dict[str, str] = {}
        for key, value in (custom_data or {}).items():
            self.set_custom_data(key, value)
        self._store = typestore or suite_typestore()
        self._topics: list[TopicInfo] = []
        self._topic_ids: dict[str, int] = {}
        self._schemas: dict[str, McapSchema] = {}
        self._channels: list[McapChannel] = []
        self._files: list[FileInfo] = []
        self._file: McapFileWriter | None = None
        self._file_start: int | None = None
        self._chunk_opened = 0
        self._chunk_first = 0
        self._opened = False
        self._failed: BagError | None = None
        self.message_count = 0

    # -- state -----------------------------------------------------------------------------
    @property
    def files(self) -> tuple[FileInfo, ...]:
        """Return the closed files so far."""
        return tuple(self._files)

    @property
    def topics(self) -> tuple[TopicInfo, ...]:
        """Return the registered topics."""
        return tuple(self._topics)

    @property
    def failed(self) -> BagError | None:
        """Return the error that stopped the writer, if any."""
        return self._failed

    def _check_open(self) -> None:
        if not self._opened:
            raise BagError(f'bag {str(self.path)!r} is not open; call open() or use "with".')
        if self._failed is not None:
            raise BagError(f'bag {str(self.path)!r} stopped after an error: {self._failed}')

    # -- set-up ----------------------------------------------------------------------------
    def open(self) -> BagWriter:
        """
        Create the bag directory and write the initial ``metadata.yaml``.

        :raises BagError: When the directory exists and is not empty, or cannot be created.
        """
        if self._opened:
            raise BagError(f'bag {str(self.path)!r} is already open.')
        if self.path.exists() and (not self.path.is_dir() or any(self.path.iterdir())):
            raise BagError(f'{str(self.path)!r} exists already and is not an empty directory; '
                           'choose a new bag path.')
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise BagError(f'cannot create bag directory {str(self.path)!r}: {err}.') from err
        self._opened = True
        self._write_metadata()
        return self

    def set_custom_data(self, key: str, value: str) -> None:
        """
        Set one custom_data entry (stored in ``metadata.yaml`` at the next split or close).

        :raises BagError: When ``key`` or ``value`` is not a string.
        """
        if not isinstance(key, str) or not isinstance(value, str):
            raise BagError(f'custom_data entries must be strings, got {key!r}: {value!r}.')
        self.custom_data[key] = value

    def add_topic(self, name: str, msgtype: str, *, offered_qos_profiles: Sequence[Qos] = (),
                  msgdef: str | None = None, type_hash: str | None = None) -> int:
        """
        Register a topic; return its id for :meth:`write` (the same id for a known topic).

        :param name: Topic name, e.g. ``/joint_states``.
        :param msgtype: Message type, e.g. ``sensor_msgs/msg/JointState``.
        :param offered_qos_profiles: QoS profiles of the topic's publishers.
        :param msgdef: ``ros2msg`` definition text (default: from the type store).
        :param type_hash: RIHS01 type hash (default: from the type store).
        :raises BagError: When the type is unknown and no definition is given, or the topic
            is known with another type.
        """
        self._check_open()
        if name in self._topic_ids:
            known = self._topics[self._topic_ids[name] - 1]
            if known.type != msgtype:
                raise BagError(f'topic {name!r} is recorded as {known.type!r}, '
                               f'not {msgtype!r}.')
            return self._topic_ids[name]
        if msgdef is None or type_hash is None:
            msgdef, type_hash = message_definition(msgtype, self._store)
        if msgtype not in self._schemas:
            self._schemas[msgtype] = McapSchema(len(self._schemas) + 1, msgtype, 'ros2msg',
                                                msgdef.encode('utf-8'))
        topic_id = len(self._topics) + 1
        info = TopicInfo(name, msgtype, tuple(offered_qos_profiles), type_hash)
        channel = McapChannel(topic_id, self._schemas[msgtype].id, name, 'cdr', (
            ('offered_qos_profiles', qos_to_yaml(info.offered_qos_profiles)),
            ('topic_type_hash', type_hash)))
        self._topics.append(info)
        self._topic_ids[name] = topic_id
        self._channels.append(channel)
        if self._file is not None:
            self._guard(self._register, self._file, channel)
        return topic_id

    def _register(self, file: McapFileWriter, channel: McapChannel) -> None:
        schema = next(s for s in self._schemas.values() if s.id == channel.schema_id)
        if schema.id not in file.schemas:
            file.add_schema(schema)
        file.add_channel(channel)

    # -- writing ---------------------------------------------------------------------------
    def _guard(self, func: Callable[..., object], *args: object) -> None:
        try:
            func(*args)
        except BagError as err:
            self._fail(err)
            raise self._failed from err

    def _fail(self, err: BagError) -> None:
        kept = sum(f.message_count for f in self._files)
        self._failed = BagError(
            f'{err} Recording stopped; the {len(self._files)} closed file(s) with {kept} '
            f'messages are kept in {str(self.path)!r} (run "gaitctl bag recover" to also '
            'salvage the interrupted file).')
        if self._file is not None:
            self._file.abort()
            self._file = None
        with contextlib.suppress(BagError):
            self._write_metadata()

    def _new_file(self, timestamp: int) -> McapFileWriter:
        name = f'{self.path.name}_{len(self._files)}.mcap'
        file = McapFileWriter(self.path / name, chunk_bytes=self.chunk_bytes)
        for channel in self._channels:
            self._register(file, channel)
        self._file = file
        self._file_start = timestamp
        return file

    def _close_file(self) -> None:
        file, self._file = self._file, None
        if file is None:
            return
        counts = tuple((self._topics[cid - 1].name, n)
                       for cid, n in sorted(file.channel_counts.items()) if n)
        start = file.start_time if file.start_time is not None else (self._file_start or 0)
        end = file.end_time if file.end_time is not None else start
        info = FileInfo(file.path.name, start, end - start, file.message_count, counts)
        file.add_metadata(CUSTOM_DATA_RECORD, self.custom_data)
        # As rosbag2's MCAP plugin does: the bag's metadata so far, in the file itself.
        serialized = build_metadata(self._topics, [*self._files, info],
                                    custom_data=self.custom_data)
        file.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(
            serialized['rosbag2_bagfile_information'], default_flow_style=False,
            sort_keys=False)})
        file.close(fsync=self.fsync)
        self._files.append(info)
        self._write_metadata()

    def _write_metadata(self) -> None:
        write_metadata(self.path, build_metadata(self._topics, self._files,
                                                 custom_data=self.custom_data))

    def write(self, topic_id: int, timestamp: int, data: bytes | bytearray | memoryview) -> None:
        """
        Write one serialized (CDR) message received at ``timestamp`` (ns since the epoch).

        Rolls over to a new file when the current one spans ``max_split_duration``.

        :raises BagError: When the topic id is unknown or the disk write fails (the writer
            then stops; the files closed before are kept and listed in ``metadata.yaml``).
        """
        self._check_open()
        if not 0 < topic_id <= len(self._topics):
            raise BagError(f'unknown topic id {topic_id!r}; register the topic with '
                           'add_topic() first.')
        file = self._file
        if file is not None and timestamp - self._file_start >= self.split_ns:  # type: ignore
            self._guard(self._close_file)
            file = None
        if file is None:
            try:
                file = self._new_file(timestamp)
            except BagError as err:
                self._fail(err)
                raise self._failed from err
            self._chunk_opened = time.monotonic_ns()
            self._chunk_first = timestamp
        elif not file.pending:
            self._chunk_opened = time.monotonic_ns()
            self._chunk_first = timestamp
        elif timestamp - self._chunk_first >= self.chunk_ns:
            self._guard(file.flush)
            self._chunk_opened = time.monotonic_ns()
            self._chunk_first = timestamp
        self._guard(file.write, topic_id, timestamp, data)
        self.message_count += 1

    def tick(self, now_ns: int | None = None) -> None:
        """
        Flush a chunk older than ``chunk_duration`` and close a file older than the split.

        Call it periodically (a 10 Hz timer) so idle topics do not keep data in memory.

        :param now_ns: Current receive-clock time in ns (default: ``time.time_ns()``).
        """
        self._check_open()
        file = self._file
        if file is None:
            return
        now = time.time_ns() if now_ns is None else now_ns
        if now - (self._file_start or now) >= self.split_ns:
            self._guard(self._close_file)
        elif time.monotonic_ns() - self._chunk_opened >= self.chunk_ns:
            self._guard(file.flush)

    def close(self) -> None:
        """Close the current file and write the final ``metadata.yaml``."""
        if not self._opened:
            return
        try:
            if self._failed is None:
                self._guard(self._close_file)
        finally:
            self._opened = False

    def __enter__(self) -> BagWriter:
        """Open the bag."""
        return self.open()

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        """Close the bag (also after an error: what was written is kept)."""
        if self._opened and self._failed is None:
            self.close()
        self._opened = False
