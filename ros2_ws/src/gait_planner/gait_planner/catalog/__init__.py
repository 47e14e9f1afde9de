"""
The catalog of systems of the dissertation, one module per system.

Each module ``gait_planner.catalog.<id>`` exposes ``DESCRIPTION``, a
:class:`gait_planner.description.SystemDescription`.  Modules are imported lazily by
:func:`get_description`, so importing the catalog costs nothing.
"""

from __future__ import annotations

import importlib
import importlib.util

from gait_planner.description import SystemDescription
from gait_planner.errors import ModelError

__all__ = ['SYSTEM_IDS', 'available_system_ids', 'get_description']

#: Catalog ids in the dissertation's order (sections 7.1.1, 7.1.2, 7.1.3, 7.2.1, 7.3, 7.4.1,
#: 7.4.2 and 9.1).
SYSTEM_IDS: tuple[str, ...] = (
    'floating_snake',
    'rr_pivot',
    'pivoting_snake',
    'kinematic_snake',
    'trikke',
    'snakeboard',
    'vi_snakeboard',
    'four_link_snake',
)


def available_system_ids() -> tuple[str, ...]:
    """Return the ids of :data:`SYSTEM_IDS` whose catalog module is present."""
    return tuple(sid for sid in SYSTEM_IDS
                 if importlib.util.find_spec(f'{__name__}.{sid}') is not None)


def get_description(system_id: str) -> SystemDescription:
    """
    Return the description of the catalog system ``system_id``.

    :param system_id: one of :data:`SYSTEM_IDS`.
    :returns: the module's ``DESCRIPTION``.
    :raises ModelError: for an unknown id (the message lists the known ids) or a system
        whose module is not present.
    """
    if system_id not in SYSTEM_IDS:
        raise ModelError(f'unknown system {system_id!r}; known systems: '
                         f'{", ".join(SYSTEM_IDS)}.')
    module_name = f'{__name__}.{system_id}'
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name != module_name:
            raise
        raise ModelError(f'system {system_id!r} has no catalog module yet '
                         f'({module_name}).') from None
    description = module.DESCRIPTION
    if not isinstance(description, SystemDescription) or description.id != system_id:
        raise ModelError(f'catalog module {module_name} must define DESCRIPTION with id '
                         f'{system_id!r}.')
    return description
