"""
rosbag2 ``metadata.yaml``, version 9 (ROS 2 Jazzy), as ``ros2 bag`` writes and expects it.

The file holds one mapping, ``rosbag2_bagfile_information``, with the keys of
:data:`REQUIRED_KEYS`. Version 9 stores each topic's ``offered_qos_profiles`` as a YAML list
of mappings with lower-case enum names (``reliable``, ``transient_local``, ...).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
import contextlib
from dataclasses import dataclass
import os
from pathlib import Path
from typing import Any

from rosbags.interfaces import Qos
from rosbags.rosbag2.metadata import dump_qos_v9, parse_qos
from rosbags.rosbag2.errors import ReaderError
import yaml

from .errors import BagError

__all__ = [
    'METADATA_FILE',
    'REQUIRED_KEYS',
    'FileInfo',
    'TopicInfo',
    'build_metadata',
    'load_metadata',
    'qos_from_yaml',
    'qos_to_yaml',
    'update_custom_data',
    'write_metadata',
]

METADATA_FILE = 'metadata.yaml'
#: Keys of ``rosbag2_bagfile_information`` that rosbag2 (Jazzy) reads.
REQUIRED_KEYS = (
    'version', 'storage_identifier', 'duration', 'starting_time', 'message_count',
    'topics_with_message_count', 'compression_format', 'compression_mode',
    'relative_file_paths', 'files', 'custom_data', 'ros_distro')
VERSION = 9


@dataclass(frozen=True)
class TopicInfo:
    """A recorded topic: name, type, offered QoS profiles and type description hash."""

    name: str
    type: str
    offered_qos_profiles: tuple[Qos, ...] = ()
    type_description_hash: str = ''
    serialization_format: str = 'cdr'


@dataclass(frozen=True)
class FileInfo:
    """One storage file of a bag and what it holds."""

    path: str
    starting_time_ns: int
    duration_ns: int
    message_count: int
    #: ``(topic name, message count)`` pairs.
    topic_counts: tuple[tuple[str, int], ...] = ()


def qos_to_yaml(profiles: Sequence[Qos]) -> str:
    """Return ``profiles`` as the YAML text rosbag2 v9 stores in an MCAP channel's metadata."""
    return yaml.safe_dump(dump_qos_v9(list(profiles)), default_flow_style=False, sort_keys=False)


def qos_from_yaml(value: str | list[Any] | None) -> tuple[Qos, ...]:
    """
    Parse offered QoS profiles (a YAML string or an already parsed list; v8 or v9 style).

    :raises BagError: When the value is not valid QoS YAML.
    """
    if not value:
        return ()
    try:
        return tuple(parse_qos(value))
    except (ReaderError, KeyError, TypeError) as err:
        raise BagError(f'invalid offered_qos_profiles {value!r}: {err}.') from err


def build_metadata(topics: Iterable[TopicInfo], files: Sequence[FileInfo], *,
                   custom_data: Mapping[str, str] | None = None,
                   ros_distro: str = 'jazzy') -> dict[str, Any]:
    """
    Return the ``metadata.yaml`` content (version 9, MCAP storage) for a bag.

    :param topics: Every topic of the bag (topics without messages are listed with count 0).
    :param files: The storage files in order.
    :param custom_data: String-to-string experiment context.
    :param ros_distro: Value of ``ros_distro``.
    """
    counts: dict[str, int] = {}
    for info in files:
        for name, count in info.topic_counts:
            counts[name] = counts.get(name, 0) + count
    nonempty = [f for f in files if f.message_count]
    start = min((f.starting_time_ns for f in nonempty), default=0)
    end = max((f.starting_time_ns + f.duration_ns for f in nonempty), default=0)
    return {'rosbag2_bagfile_information': {
        'version': VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': max(0, end - start)},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': sum(f.message_count for f in files),
        'topics_with_message_count': [
            {'topic_metadata': {
                'name': t.name,
                'type': t.type,
                'serialization_format': t.serialization_format,
                'offered_qos_profiles': dump_qos_v9(list(t.offered_qos_profiles)),
                'type_description_hash': t.type_description_hash,
            }, 'message_count': counts.get(t.name, 0)}
            for t in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [f.path for f in files],
        'files': [
            {'path': f.path,
             'starting_time': {'nanoseconds_since_epoch': f.starting_time_ns},
             'duration': {'nanoseconds': f.duration_ns},
             'message_count': f.message_count}
            for f in files],
        'custom_data': dict(custom_data) if custom_data else None,
        'ros_distro': ros_distro,
    }}


def write_metadata(bag_dir: Path, content: Mapping[str, Any]) -> Path:
    """
    Write ``metadata.yaml`` atomically (temporary file, then rename), so a crash keeps the old.

    :raises BagError: When the file cannot be written (the previous version stays).
    """
    path = Path(bag_dir) / METADATA_FILE
    tmp = path.with_name(METADATA_FILE + '.tmp')
    try:
        with open(tmp, 'w', encoding='utf-8') as fh:
            yaml.safe_dump(dict(content), fh, default_flow_style=False, sort_keys=False)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as err:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise BagError(f'writing {str(path)!r} failed: {err}; the previous metadata is kept.'
                       ) from err
    return path


def load_metadata(bag_dir: Path) -> dict[str, Any]:
    """
    Read and check a bag's ``metadata.yaml``; return ``rosbag2_bagfile_information``.

    :raises BagError: When ``bag_dir`` is not a bag directory, the YAML does not parse, a
        required key is missing, or the version is newer than 9.
    """
    bag_dir = Path(bag_dir)
    path = bag_dir / METADATA_FILE
    if not bag_dir.is_dir():
        raise BagError(f'{str(bag_dir)!r} is not a directory, so not a rosbag2 bag.')
    if not path.is_file():
        raise BagError(f'{str(bag_dir)!r} is not a rosbag2 bag: it has no {METADATA_FILE} '
                       "(if a recording was interrupted, run 'gaitctl bag recover').")
    try:
        content = yaml.safe_load(path.read_text(encoding='utf-8'))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise BagError(f'cannot parse {str(path)!r}: {err}.') from err
    info = content.get('rosbag2_bagfile_information') if isinstance(content, dict) else None
    if not isinstance(info, dict):
        raise BagError(f'{str(path)!r} has no rosbag2_bagfile_information mapping.')
    missing = [k for k in ('version', 'storage_identifier', 'relative_file_paths',
                           'topics_with_message_count') if k not in info]
    if missing:
        raise BagError(f'{str(path)!r} lacks the keys {missing}.')
    if not isinstance(info['version'], int) or info['version'] > VERSION:
        raise BagError(f'{str(path)!r} has unsupported version {info["version"]!r} '
                       f'(at most {VERSION}).')
    return info


def update_custom_data(bag_dir: Path | str, entries: Mapping[str, str]) -> dict[str, str]:
    """
    Add or replace custom_data entries of a finished bag (the experiment context).

    Use it to store what was only known after the recording started, e.g. the planner's
    prediction (``gait_suite/prediction``) or the gait request (``gait_suite/gait_request``),
    as YAML text. ``metadata.yaml`` is rewritten atomically; nothing else changes.

    :returns: The bag's custom_data after the update.
    :raises BagError: When ``bag_dir`` is not a bag or an entry is not string to string.
    """
    bag_dir = Path(bag_dir)
    load_metadata(bag_dir)  # checks that it is a bag
    for key, value in entries.items():
        if not isinstance(key, str) or not isinstance(value, str):
            raise BagError(f'custom_data entries must be strings, got {key!r}: {value!r}.')
    content = yaml.safe_load((bag_dir / METADATA_FILE).read_text(encoding='utf-8'))
    info = content['rosbag2_bagfile_information']
    custom = dict(info.get('custom_data') or {})
    custom.update(entries)
    info['custom_data'] = custom
    write_metadata(bag_dir, content)
    return custom
