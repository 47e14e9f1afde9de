"""
``gaitplan systems [--json]``: every system, with fiber, base variables, type and origin.

The built-in catalog first, then each description file on GAIT_SYSTEM_PATH; ``origin`` is
'built-in' or the file's path.  A broken or refused file is reported on stderr (one line
each) and makes the exit code 2; the other systems are still listed.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from gait_mechanics.catalog import available_system_ids, SYSTEM_IDS
from gait_mechanics.errors import ModelError

__all__ = ['register', 'system_records']


def _record(sid: str, origin: str, model: Any) -> dict[str, Any]:
    return {
        'id': sid, 'title': model.title, 'section': model.section, 'origin': origin,
        'fiber': model.group.name, 'fiber_coordinates': list(model.fiber_coordinates),
        'base_coordinates': list(model.base_coordinates), 'type': model.system_type,
        'l': model.l, 'm': model.m, 'k': model.k,
        'parameters': dict(model.parameters),
        'parameter_sets': sorted(model.meta.get('parameter_sets', {})),
    }


def system_records(errors: list[str] | None = None) -> list[dict[str, Any]]:
    """
    Return one record per system (id, title, section, origin, fiber, ...).

    :param errors: collects one line per broken file on GAIT_SYSTEM_PATH (else they raise).
    """
    from gait_mechanics.model import load_model
    from gait_mechanics.registry import list_systems, load_system

    present = set(available_system_ids())
    records = []
    for source in list_systems(errors=errors):
        if source.builtin:
            if source.id in present:
                records.append(_record(source.id, 'built-in', load_model(source.id)))
            continue
        try:
            records.append(_record(source.id, source.origin, load_system(source.origin)))
        except ModelError as exc:
            if errors is None:
                raise
            errors.append(str(exc).splitlines()[0])
    return records


def _run(args: argparse.Namespace) -> int:
    errors: list[str] = []
    try:
        records = system_records(errors)
    except ModelError as exc:
        print(f'error: {str(exc).splitlines()[0]}', file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(records, indent=2))
    else:
        missing = [s for s in SYSTEM_IDS if s not in {r['id'] for r in records}]
        print(f'{"id":16s} {"section":8s} {"fiber":6s} {"base":24s} {"type":22s} title '
              '(origin)')
        for rec in records:
            base = ','.join(rec['base_coordinates'])
            origin = '' if rec['origin'] == 'built-in' else f' ({rec["origin"]})'
            print(f'{rec["id"]:16s} {rec["section"][:8]:8s} {rec["fiber"]:6s} {base:24s} '
                  f'{rec["type"]:22s} {rec["title"]}{origin}')
        for sid in missing:
            print(f'{sid:16s} (catalog module not present)')
    for line in errors:
        print(f'error: {line}', file=sys.stderr)
    return 2 if errors else 0


def register(subparsers: Any) -> None:
    """Add the ``systems`` verb."""
    parser = subparsers.add_parser('systems', help='list the systems (built-in and files)',
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--json', action='store_true', help='print JSON')
    parser.set_defaults(func=_run)
