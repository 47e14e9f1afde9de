"""
Read rosbag2 bags (any rosbag2 v4-v9 MCAP or sqlite3 bag) through ``rosbags``.

:class:`BagReader` adds to ``rosbags.rosbag2.Reader`` the suite's message types (for
deserialising), the bag's custom_data, topic selection with a clear error for an unknown
topic, and :class:`BagError` in place of the library's mixed exceptions.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
import struct
from types import TracebackType
from typing import Any

from rosbags.interfaces import Connection, ConnectionExtRosbag2
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.errors import ReaderError
from rosbags.typesys.store import Typestore

from .errors import BagError
from .metadata import load_metadata, TopicInfo
from .types import suite_typestore

__all__ = ['BagMessage', 'BagReader']


@dataclass(frozen=True)
class BagMessage:
    """One recorded message: topic, type, receive time (ns since the epoch) and CDR bytes."""

    topic: str
    msgtype: str
    timestamp: int
    data: bytes


class BagReader:
    """
    Open a bag directory for reading; a context manager.

    Usage::

        with BagReader(path) as bag:
            for message in bag.messages(['/joint_states']):
                state = bag.deserialize(message)
    """

    def __init__(self, path: Path | str, *, typestore: Typestore | None = None) -> None:
        """
        Check that ``path`` is a bag directory (nothing is opened before :meth:`open`).

        :raises BagError: When ``path`` is not a rosbag2 bag directory.
        """
        self.path = Path(path)
        self.metadata = load_metadata(self.path)
        self.store = typestore or suite_typestore()
        self._reader: Reader | None = None

    def open(self) -> BagReader:
        """
        Open every storage file of the bag.

        :raises BagError: When a file is missing, not MCAP/sqlite3, or corrupted.
        """
        try:
            reader = Reader(self.path)
            reader.open()
        except (ReaderError, FileNotFoundError, OSError, ValueError, KeyError) as err:
            raise BagError(f'cannot open bag {str(self.path)!r}: {err} '
                           "(for an interrupted recording run 'gaitctl bag recover').") from err
        self._reader = reader
        return self

    def close(self) -> None:
        """Close the bag."""
        reader, self._reader = self._reader, None
        if reader is not None:
            reader.close()

    def __enter__(self) -> BagReader:
        """Open the bag."""
        return self.open()

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        """Close the bag."""
        self.close()

    @property
    def reader(self) -> Reader:
        """
        Return the underlying ``rosbags`` reader.

        :raises BagError: When the bag is not open.
        """
        if self._reader is None:
            raise BagError(f'bag {str(self.path)!r} is not open; use "with BagReader(...)".')
        return self._reader

    @property
    def custom_data(self) -> dict[str, str]:
        """Return the experiment context (the bag's custom_data); empty when there is none."""
        return dict(self.metadata.get('custom_data') or {})

    @property
    def start_time(self) -> int:
        """Return the earliest receive time (ns)."""
        return self.reader.start_time

    @property
    def end_time(self) -> int:
        """Return the latest receive time plus 1 ns."""
        return self.reader.end_time

    @property
    def message_count(self) -> int:
        """Return the number of messages of the bag."""
        return self.reader.message_count

    def topics(self) -> dict[str, TopicInfo]:
        """Return the recorded topics by name, with type, offered QoS and type hash."""
        out: dict[str, TopicInfo] = {}
        for conn in self.reader.connections:
            ext = conn.ext
            qos = tuple(ext.offered_qos_profiles) if isinstance(ext, ConnectionExtRosbag2) else ()
            out.setdefault(conn.topic, TopicInfo(conn.topic, conn.msgtype, qos, conn.digest))
        return out

    def message_counts(self) -> dict[str, int]:
        """Return the message count of each topic."""
        counts: dict[str, int] = {}
        for conn in self.reader.connections:
            counts[conn.topic] = counts.get(conn.topic, 0) + conn.msgcount
        return counts

    def _connections(self, topics: Iterable[str] | None) -> list[Connection]:
        conns = self.reader.connections
        if topics is None:
            return list(conns)
        wanted = list(topics)
        known = {c.topic for c in conns}
        unknown = [t for t in wanted if t not in known]
        if unknown:
            raise BagError(f'topic(s) {unknown} not in bag {str(self.path)!r}; it has '
                           f'{sorted(known)}.')
        return [c for c in conns if c.topic in wanted]

    def messages(self, topics: Iterable[str] | None = None, *, start: int | None = None,
                 stop: int | None = None) -> Iterator[BagMessage]:
        """
        Yield the messages of ``topics`` (default: all) in receive-time order.

        :param topics: Topic names to read; each must be in the bag.
        :param start: Only messages at or after this receive time (ns).
        :param stop: Only messages before this receive time (ns).
        :raises BagError: When a topic is not in the bag or a file is corrupted.
        """
        conns = self._connections(topics)
        if not conns:
            return
        try:
            for conn, timestamp, data in self.reader.messages(conns, start=start, stop=stop):
                yield BagMessage(conn.topic, conn.msgtype, timestamp, bytes(data))
        except (ReaderError, ValueError, OSError) as err:
            raise BagError(f'bag {str(self.path)!r} is corrupted: {err} '
                           "(run 'gaitctl bag recover' to keep its intact part).") from err

    def deserialize(self, message: BagMessage) -> Any:
        """
        Return the message object of ``message`` (a ``rosbags`` dataclass).

        :raises BagError: When the type is unknown or the bytes do not decode.
        """
        try:
            return self.store.deserialize_cdr(message.data, message.msgtype)
        except KeyError as err:
            raise BagError(f'unknown message type {message.msgtype!r} on topic '
                           f'{message.topic!r}.') from err
        except (ValueError, IndexError, TypeError, struct.error) as err:
            raise BagError(f'message on {message.topic!r} at {message.timestamp} does not '
                           f'decode as {message.msgtype}: {err}.') from err
