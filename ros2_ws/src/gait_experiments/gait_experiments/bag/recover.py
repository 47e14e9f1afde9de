"""
Recover a bag after its recorder died: repair its MCAP files and rebuild ``metadata.yaml``.

Every ``*.mcap`` file of the directory is scanned record by record. A closed, intact file is
kept as it is. A file without its footer (the recorder was killed while writing it) or with a
damaged chunk is rewritten with its intact messages (chunks whose CRC-32 matches); the
original is kept beside it as ``<name>.damaged`` (renamed before the repaired file takes its
place, so that nothing is lost if recovery itself is interrupted), and so is a file with no
intact message at all, which leaves the bag. ``metadata.yaml`` is then rebuilt from the files
present, keeping the custom_data and QoS of the old metadata when it can be read (or else
those each file carries).
"""

from __future__ import annotations

from dataclasses import dataclass
import os
from pathlib import Path
import re
from typing import Any

from .errors import BagError
from .mcap import McapScan, rewrite_file, scan_file
from .metadata import (
    build_metadata, FileInfo, load_metadata, qos_from_yaml, TopicInfo, write_metadata)
from .writer import CUSTOM_DATA_RECORD

__all__ = ['DAMAGED_SUFFIX', 'RecoverReport', 'recover_bag']

#: Suffix of the copy of a damaged file that recovery keeps beside the repaired one.
DAMAGED_SUFFIX = '.damaged'


@dataclass(frozen=True)
class RecoverReport:
    """What :func:`recover_bag` did."""

    path: Path
    files: tuple[FileInfo, ...]
    repaired: tuple[str, ...]
    dropped: tuple[str, ...]
    problems: tuple[str, ...]
    #: Original file name -> name of the damaged copy kept beside it.
    kept: tuple[tuple[str, str], ...] = ()

    @property
    def message_count(self) -> int:
        """Return the number of messages of the recovered bag."""
        return sum(f.message_count for f in self.files)

    def summary(self) -> str:
        """Return a short human-readable account."""
        lines = [f'recovered {str(self.path)!r}: {len(self.files)} file(s), '
                 f'{self.message_count} messages']
        kept = dict(self.kept)
        lines += [f'  repaired {name} (the damaged original is kept as {kept[name]})'
                  if name in kept else f'  repaired {name}' for name in self.repaired]
        lines += [f'  dropped {name} (no intact message; kept as {kept[name]})'
                  if name in kept else f'  dropped {name} (no intact message)'
                  for name in self.dropped]
        lines += [f'  {p}' for p in self.problems]
        return '\n'.join(lines)


def _file_order(path: Path) -> tuple[int, str]:
    match = re.search(r'_(\d+)\.mcap$', path.name)
    return (int(match.group(1)) if match else -1, path.name)


def _keep_damaged(path: Path) -> str:
    """Rename a damaged file to ``<name>.damaged`` (``.damaged.1``, ... if taken); the name."""
    target = path.with_name(path.name + DAMAGED_SUFFIX)
    n = 1
    while target.exists():
        target = path.with_name(f'{path.name}{DAMAGED_SUFFIX}.{n}')
        n += 1
    try:
        os.replace(path, target)
    except OSError as err:
        raise BagError(f'cannot keep the damaged file {str(path)!r} as {target.name!r}: '
                       f'{err.strerror or err}.') from err
    return target.name


def _file_info(scan: McapScan) -> FileInfo:
    counts: dict[str, int] = {}
    start, end = None, None
    for cid, _seq, log_time, _data in scan.messages:
        channel = scan.channels.get(cid)
        if channel is None:
            continue
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        start = log_time if start is None or log_time < start else start
        end = log_time if end is None or log_time > end else end
    start = start or 0
    return FileInfo(scan.path.name, start, (end or start) - start, sum(counts.values()),
                    tuple(counts.items()))


def recover_bag(path: Path | str) -> RecoverReport:
    """
    Repair the MCAP files of a bag directory and rebuild its ``metadata.yaml``.

    Safe to run on a healthy bag (it then only rewrites the metadata) and to run twice.

    :param path: The bag directory.
    :returns: A :class:`RecoverReport`.
    :raises BagError: When ``path`` is not a directory or holds no MCAP file.
    """
    path = Path(path)
    if not path.is_dir():
        raise BagError(f'{str(path)!r} is not a directory, so not a bag to recover.')
    files = sorted(path.glob('*.mcap'), key=_file_order)
    if not files:
        raise BagError(f'{str(path)!r} holds no .mcap file: nothing to recover '
                       '(only MCAP bags written by this suite can be recovered).')
    old: dict[str, Any] = {}
    try:
        old = load_metadata(path)
    except BagError:
        old = {}
    old_topics = {t['topic_metadata']['name']: t['topic_metadata']
                  for t in old.get('topics_with_message_count') or []
                  if isinstance(t, dict) and 'topic_metadata' in t}
    custom_data: dict[str, str] = dict(old.get('custom_data') or {})

    topics: dict[str, TopicInfo] = {}
    infos: list[FileInfo] = []
    repaired: list[str] = []
    dropped: list[str] = []
    problems: list[str] = []
    kept: list[tuple[str, str]] = []
    for file in files:
        try:
            scan = scan_file(file)
        except BagError as err:
            problems.append(str(err))
            kept.append((file.name, _keep_damaged(file)))
            dropped.append(file.name)
            continue
        problems += [f'{file.name}: {p}' for p in scan.problems]
        if not custom_data and CUSTOM_DATA_RECORD in scan.metadata:
            custom_data = dict(scan.metadata[CUSTOM_DATA_RECORD])
        for channel in scan.channels.values():
            if channel.topic in topics or channel.schema_id not in scan.schemas:
                continue
            meta = dict(channel.metadata)
            known = old_topics.get(channel.topic, {})
            qos = known.get('offered_qos_profiles') or meta.get('offered_qos_profiles')
            topics[channel.topic] = TopicInfo(
                channel.topic, scan.schemas[channel.schema_id].name, qos_from_yaml(qos),
                known.get('type_description_hash') or meta.get('topic_type_hash', ''))
        if not scan.messages:
            kept.append((file.name, _keep_damaged(file)))
            dropped.append(file.name)
            continue
        if not scan.intact:
            tmp = file.with_name(file.name + '.recovering')
            if tmp.exists():
                tmp.unlink()
            rewrite_file(scan, tmp)
            kept.append((file.name, _keep_damaged(file)))
            os.replace(tmp, file)
            repaired.append(file.name)
        infos.append(_file_info(scan))
    ordered = sorted(topics.values(), key=lambda t: (
        list(old_topics).index(t.name) if t.name in old_topics else len(old_topics), t.name))
    write_metadata(path, build_metadata(ordered, infos, custom_data=custom_data))
    return RecoverReport(path, tuple(infos), tuple(repaired), tuple(dropped), tuple(problems),
                         tuple(kept))
