"""
Message types of the suite for rosbags: the Jazzy type store plus ``gait_interfaces``.

The suite's own messages (``gait_interfaces/msg/*``) are registered from their ``.msg``
files, in the package's share directory found through the ament index
(``get_package_share_directory('gait_interfaces')/msg``).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys import get_typestore, get_types_from_msg, Stores
from rosbags.typesys.store import Typestore

from .errors import BagError

__all__ = ['default_message', 'interface_msg_dirs', 'message_definition', 'suite_typestore']

_INTERFACE_PACKAGES = ('gait_interfaces',)


def interface_msg_dirs(package: str = 'gait_interfaces') -> list[Path]:
    """Return the directories holding ``package``'s ``.msg`` files (none: not installed)."""
    try:  # (lazily: the bag library runs without ROS, then without the suite's own types)
        from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
    except ImportError:
        return []
    try:
        share = Path(get_package_share_directory(package))
    except (PackageNotFoundError, ValueError, OSError):  # not installed, no ament index
        return []
    return [share / 'msg'] if (share / 'msg').is_dir() else []


@lru_cache(maxsize=1)
def suite_typestore() -> Typestore:
    """Return the ROS 2 Jazzy type store extended with the suite's own message types."""
    store = get_typestore(Stores.ROS2_JAZZY)
    for package in _INTERFACE_PACKAGES:
        dirs = interface_msg_dirs(package)
        if not dirs:
            continue
        types = {}
        for msg_file in sorted(dirs[0].glob('*.msg')):
            name = f'{package}/msg/{msg_file.stem}'
            types.update(get_types_from_msg(msg_file.read_text(encoding='utf-8'), name))
        store.register(types)
    return store


def message_definition(msgtype: str, store: Typestore | None = None) -> tuple[str, str]:
    """
    Return the ``ros2msg`` definition text and the RIHS01 hash of ``msgtype``.

    :param msgtype: Full type name, e.g. ``sensor_msgs/msg/JointState``.
    :param store: Type store to use (default: :func:`suite_typestore`).
    :returns: ``(definition, 'RIHS01_...')``.
    :raises BagError: When the type store does not know ``msgtype``.
    """
    store = store or suite_typestore()
    if msgtype not in store.fielddefs:
        raise BagError(
            f'unknown message type {msgtype!r}: not in the Jazzy type store nor in '
            'gait_interfaces; register its definition first.')
    msgdef, _ = store.generate_msgdef(msgtype, ros_version=2)
    return msgdef, store.hash_rihs01(msgtype)


_NUMPY = {'bool': 'bool', 'byte': 'uint8', 'char': 'uint8', 'int8': 'int8', 'uint8': 'uint8',
          'int16': 'int16', 'uint16': 'uint16', 'int32': 'int32', 'uint32': 'uint32',
          'int64': 'int64', 'uint64': 'uint64', 'float32': 'float32', 'float64': 'float64'}


def _default(node: tuple[Any, Any], store: Typestore) -> Any:
    kind, detail = node
    if kind == Nodetype.BASE:
        name = detail[0]
        return '' if name in ('string', 'wstring') else (False if name == 'bool' else (
            0.0 if name.startswith('float') else 0))
    if kind == Nodetype.NAME:
        return default_message(detail, store)
    sub, size = detail
    if sub[0] == Nodetype.BASE and sub[1][0] in _NUMPY:
        return np.zeros(size if kind == Nodetype.ARRAY else 0, dtype=_NUMPY[sub[1][0]])
    return [_default(sub, store) for _ in range(size if kind == Nodetype.ARRAY else 0)]


def default_message(msgtype: str, store: Typestore | None = None, **fields: Any) -> Any:
    """
    Return a ``rosbags`` message of ``msgtype`` with default (zero) fields, some overridden.

    Handy to build messages for bags without naming every field (and so without breaking
    when a message gains a field).

    :raises BagError: When the type is unknown or a field name is not in the type.
    """
    store = store or suite_typestore()
    if msgtype not in store.fielddefs:
        raise BagError(f'unknown message type {msgtype!r}.')
    names = [name for name, _ in store.fielddefs[msgtype][1]]
    unknown = sorted(set(fields) - set(names))
    if unknown:
        raise BagError(f'{msgtype} has no field(s) {unknown}; it has {names}.')
    values = {name: fields[name] if name in fields else _default(node, store)
              for name, node in store.fielddefs[msgtype][1]}
    return store.types[msgtype](**values)
