"""
``gaitplan derive FILE [--route auto|symbolic|numeric] [--json]``: validate and compile.

Reads a system description file (safe YAML, whitelist expressions), refuses a schema error or
an impossible system with one line naming the file, line and key (exit code 2), derives the
reduced equations and stores the compiled model in the content-keyed cache, so that later
verbs load it without sympy.  Prints the system's type, dimensions, route and derivation time.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from gait_mechanics.errors import GaitError, ModelError

__all__ = ['register']


def _run(args: argparse.Namespace) -> int:
    from gait_mechanics.description_file import load_description_file
    from gait_mechanics.model import compile_description
    from gait_mechanics.numeric_route import choose_route
    from gait_mechanics.registry import resolve_system

    start = time.perf_counter()
    try:
        source = resolve_system(args.file if args.file.endswith(('.yaml', '.yml')) or '/' in
                                args.file else f'./{args.file}')
        desc = load_description_file(source.path)
        route = choose_route(desc, args.route)
        model = compile_description(desc, route=args.route)
    except (ModelError, GaitError) as exc:
        print(f'error: {str(exc).splitlines()[0]}', file=sys.stderr)
        return 2
    seconds = time.perf_counter() - start
    rec = {'id': model.system_id, 'file': str(source.path), 'type': model.system_type,
           'fiber': model.group.name, 'base_coordinates': list(model.base_coordinates),
           'l': model.l, 'm': model.m, 'k': model.k, 'route': route,
           'seconds': round(seconds, 3)}
    if args.json:
        print(json.dumps(rec))
    else:
        print(f'{rec["id"]}: {rec["type"]}, fiber {rec["fiber"]}, base '
              f'{",".join(rec["base_coordinates"])} (l={rec["l"]}, m={rec["m"]}, '
              f'k={rec["k"]}); {route} route, {seconds:.2f} s (cached)')
    return 0


def register(subparsers: Any) -> None:
    """Add the ``derive`` verb."""
    parser = subparsers.add_parser('derive', help='validate and compile a description file',
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('file', metavar='FILE', help='system description file (.yaml)')
    parser.add_argument('--route', choices=('auto', 'symbolic', 'numeric'), default='auto',
                        help='derivation route (auto: numeric for viscous systems and more '
                        'than three base variables)')
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.set_defaults(func=_run)
