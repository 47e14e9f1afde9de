"""``gaitplan systems [--json]``: the catalog, with fiber, base variables and type."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from gait_mechanics.catalog import SYSTEM_IDS, available_system_ids
from gait_mechanics.errors import ModelError

__all__ = ['register', 'system_records']


def system_records() -> list[dict[str, Any]]:
    """Return one record per available catalog system (id, title, section, fiber, ...)."""
    from gait_mechanics.model import load_model

    records = []
    for sid in available_system_ids():
        model = load_model(sid)
        records.append({
            'id': sid, 'title': model.title, 'section': model.section,
            'fiber': model.group.name, 'fiber_coordinates': list(model.fiber_coordinates),
            'base_coordinates': list(model.base_coordinates), 'type': model.system_type,
            'l': model.l, 'm': model.m, 'k': model.k,
            'parameters': dict(model.parameters),
            'parameter_sets': sorted(model.meta.get('parameter_sets', {})),
        })
    return records


def _run(args: argparse.Namespace) -> int:
    try:
        records = system_records()
    except ModelError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(records, indent=2))
        return 0
    missing = [s for s in SYSTEM_IDS if s not in {r['id'] for r in records}]
    print(f'{"id":16s} {"section":8s} {"fiber":6s} {"base":24s} {"type":22s} title')
    for rec in records:
        base = ','.join(rec['base_coordinates'])
        print(f'{rec["id"]:16s} {rec["section"]:8s} {rec["fiber"]:6s} {base:24s} '
              f'{rec["type"]:22s} {rec["title"]}')
    for sid in missing:
        print(f'{sid:16s} (catalog module not present)')
    return 0


def register(subparsers: Any) -> None:
    """Add the ``systems`` verb."""
    parser = subparsers.add_parser('systems', help='list the catalog systems',
                                   description=__doc__)
    parser.add_argument('--json', action='store_true', help='print JSON')
    parser.set_defaults(func=_run)
