"""``gaitplan gaits SYSTEM [--json]``: the library gaits of a system with the thesis' claims."""

from __future__ import annotations

import argparse
from typing import Any

from gait_mechanics.cli.gait_common import guarded, print_json

__all__ = ['register', 'spec_record']


def spec_record(spec: Any) -> dict[str, Any]:
    """Return the JSON record of one library gait."""
    gait = spec.gait
    record: dict[str, Any] = {
        'name': spec.name,
        'description': spec.description,
        'source': spec.source,
        'reconstruction': spec.reconstruction,
        'errata': list(spec.errata),
        'representation': type(gait).__name__,
        'claim': {
            'direction': spec.claim.direction,
            'sign': spec.claim.sign,
            'zero': list(spec.claim.zero),
            'measure': spec.claim.measure,
            'gait_class': spec.claim.gait_class,
            'text': spec.claim.text,
        },
        'expected': spec.expected,
    }
    if hasattr(gait, 'expressions'):
        record['expressions'] = list(gait.expressions)
    if hasattr(gait, 'vertices'):
        record['vertices'] = [list(v) for v in gait.vertices]
    return record


@guarded
def _run(args: argparse.Namespace) -> int:
    from gait_mechanics.gaits import library_gaits

    specs = library_gaits(args.system)
    if args.json:
        print_json({'system': args.system, 'gaits': [spec_record(s) for s in specs]})
        return 0
    for spec in specs:
        mark = ' (reconstruction)' if spec.reconstruction else ''
        sign = {1: '+', -1: '-', 0: ''}[spec.claim.sign]
        print(f'{spec.name:16s} {spec.claim.gait_class:15s} {sign}{spec.claim.direction:6s} '
              f'{spec.source}{mark}')
        print(f'{"":16s} {spec.description}')
    return 0


def register(subparsers: Any) -> None:
    """Add the ``gaits`` verb."""
    parser = subparsers.add_parser('gaits', help='list the library gaits of a system',
                                   description=__doc__)
    parser.add_argument('system', metavar='SYSTEM', help='catalog system id')
    parser.add_argument('--json', action='store_true', help='print JSON')
    parser.set_defaults(func=_run)
