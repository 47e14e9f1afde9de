"""
The catalog of systems of the dissertation, one module per system.

Each module ``gait_mechanics.catalog.<id>`` exposes ``DESCRIPTION``, a
:class:`gait_mechanics.description.SystemDescription`.  Modules are imported lazily by
:func:`get_description`, so importing the catalog costs nothing.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import TYPE_CHECKING

from gait_mechanics.errors import ModelError

if TYPE_CHECKING:  # the description module imports sympy; keep the registry light
    from gait_mechanics.description import SystemDescription

__all__ = ['SYSTEM_IDS', 'available_system_ids', 'get_description', 'module_path']

#: Catalog ids: the dissertation's systems in its order (sections 7.1.1, 7.1.2, 7.1.3, 7.2.1,
#: 7.3, 7.4.1, 7.4.2 and 9.1), then the low-Reynolds-number swimmer.
SYSTEM_IDS: tuple[str, ...] = (
    'floating_snake',
    'rr_pivot',
    'pivoting_snake',
    'kinematic_snake',
    'trikke',
    'snakeboard',
    'vi_snakeboard',
    'four_link_snake',
    'purcell_swimmer',
)


def available_system_ids() -> tuple[str, ...]:
    """Return the ids of :data:`SYSTEM_IDS` whose catalog module is present."""
    here = Path(__file__).resolve().parent
    return tuple(sid for sid in SYSTEM_IDS if (here / f'{sid}.py').is_file())


def _check_id(system_id: str) -> None:
    if system_id not in SYSTEM_IDS:
        raise ModelError(f'unknown system {system_id!r}; known systems: '
                         f'{", ".join(SYSTEM_IDS)}.')


def module_path(system_id: str) -> Path:
    """
    Return the source file of the catalog module of ``system_id`` (without importing it).

    :raises ModelError: for an unknown id.
    """
    _check_id(system_id)
    return Path(__file__).resolve().parent / f'{system_id}.py'


def get_description(system_id: str) -> SystemDescription:
    """
    Return the description of the catalog system ``system_id``.

    :param system_id: one of :data:`SYSTEM_IDS`.
    :returns: the module's ``DESCRIPTION``.
    :raises ModelError: for an unknown id (the message lists the known ids) or a system
        whose module is not present.
    """
    from gait_mechanics.description import SystemDescription

    _check_id(system_id)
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
