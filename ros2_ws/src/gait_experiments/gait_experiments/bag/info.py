"""
Describe a bag the way ``ros2 bag info`` (Jazzy) does, from its ``metadata.yaml``.

Unlike ``ros2 bag info`` it also says when the bag was not closed cleanly, by the marks the
writer leaves (:mod:`gait_experiments.bag.writer`): every file it finished is listed in
``metadata.yaml`` and ends with the MCAP footer, so a file that is not listed, or has no
footer, was being written when the recorder died.
"""

from __future__ import annotations

from pathlib import Path
import time
from typing import Any

from .errors import BagError
from .mcap import file_closed
from .metadata import load_metadata

__all__ = ['format_info', 'format_size', 'format_time', 'unclean_files']

_INDENT = ' ' * 19


def format_size(size: float) -> str:
    """Return a byte count as rosbag2 prints it, e.g. ``16.0 KiB``."""
    for unit in ('B', 'KiB', 'MiB', 'GiB', 'TiB'):
        if size < 1024 or unit == 'TiB':
            return f'{size:.1f} {unit}'
        size /= 1024
    raise AssertionError('unreachable')


def format_time(ns: int) -> str:
    """Return a time as ``Mon DD YYYY HH:MM:SS.nnnnnnnnn (seconds.nanoseconds)`` (local)."""
    sec, nsec = divmod(int(ns), 1_000_000_000)
    stamp = time.strftime('%b %e %Y %H:%M:%S', time.localtime(sec))
    return f'{stamp}.{nsec:09d} ({sec}.{nsec:09d})'


def unclean_files(path: Path | str, listed: list[str]) -> list[str]:
    """
    Return what shows that the bag at ``path`` was not closed cleanly ([] when it was).

    :param listed: The ``relative_file_paths`` of its metadata.
    """
    path = Path(path)
    names = [Path(f).name for f in listed]
    found: list[str] = []
    for name in names:
        file = path / name
        if not file.is_file():
            found.append(f'{name} is listed but missing')
    for file in sorted(path.glob('*.mcap')):
        try:
            closed = file_closed(file)
        except BagError:
            closed = False
        if file.name not in names:
            found.append(f'{file.name} is not in metadata.yaml'
                         + ('' if closed else ' and has no MCAP footer'))
        elif not closed:
            found.append(f'{file.name} has no MCAP footer')
    return found


def format_info(path: Path | str, *, custom_data: bool = False) -> str:
    """
    Return the ``ros2 bag info`` text of the bag at ``path``.

    :param path: The bag directory.
    :param custom_data: Also list the custom_data entries (``ros2 bag info`` does not).
    :raises BagError: When ``path`` is not a bag.

    A bag that was not closed cleanly gets a last line ``Warning: ...`` saying why and that
    ``gaitctl bag recover`` repairs it.
    """
    path = Path(path)
    info: dict[str, Any] = load_metadata(path)
    files = [str(f) for f in info.get('relative_file_paths') or []]
    size = sum((path / Path(f).name).stat().st_size for f in files
               if (path / Path(f).name).is_file())
    start = int((info.get('starting_time') or {}).get('nanoseconds_since_epoch', 0))
    duration = int((info.get('duration') or {}).get('nanoseconds', 0))
    topics = info.get('topics_with_message_count') or []
    lines = [f'Files:             {files[0] if files else ""}']
    lines += [_INDENT + f for f in files[1:]]
    lines += [
        f'Bag size:          {format_size(size)}',
        f'Storage id:        {info.get("storage_identifier", "")}',
        f'ROS Distro:        {info.get("ros_distro", "")}',
        f'Duration:          {duration // 1_000_000_000}.{duration % 1_000_000_000:09d}s',
        f'Start:             {format_time(start)}',
        f'End:               {format_time(start + duration)}',
        f'Messages:          {info.get("message_count", 0)}',
    ]
    topic_lines = [
        f'Topic: {t["topic_metadata"]["name"]} | Type: {t["topic_metadata"]["type"]} | '
        f'Count: {t.get("message_count", 0)} | Serialization Format: '
        f'{t["topic_metadata"].get("serialization_format", "cdr")}'
        for t in topics]
    lines.append(f'Topic information: {topic_lines[0] if topic_lines else ""}')
    lines += [_INDENT + t for t in topic_lines[1:]]
    lines += ['Service:           0', 'Service information: ']
    if custom_data:
        for key, value in sorted((info.get('custom_data') or {}).items()):
            first = str(value).splitlines()[0] if str(value) else ''
            lines.append(f'Custom data:       {key}: {first[:60]}')
    unclean = unclean_files(path, files)
    if unclean:
        shown = '; '.join(unclean[:4]) + ('; ...' if len(unclean) > 4 else '')
        lines.append(f'Warning:           not closed cleanly (its recorder was interrupted, or '
                     f'is still writing): {shown}; run "gaitctl bag recover {path}"')
    return '\n'.join(lines)
