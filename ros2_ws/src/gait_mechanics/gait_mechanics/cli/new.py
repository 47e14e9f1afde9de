"""
``gaitplan new chain --links N --kind floating|wheeled|viscous [...] --out FILE``.

Writes the description file of an N-link planar chain (:mod:`gait_mechanics.chains`) for the
user to edit: links 1..N from tail to head, alpha_i = theta_{i+1} - theta_i.  ``--lengths`` and
``--masses`` take one comma-separated value per link; ``--frame`` puts the body frame at the
middle link (default), the centre of mass, the head or the tail link; ``--wheels 1,3,5`` picks
the links carrying a wheel set (wheeled chains; default first, middle, last).  The file is
validated before it is written (an existing file is kept unless ``--force``).
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
from typing import Any

from gait_mechanics.errors import ModelError

__all__ = ['register']


def _floats(text: str | None, option: str) -> list[float] | None:
    if text is None:
        return None
    try:
        return [float(v) for v in text.split(',')]
    except ValueError:
        raise ModelError(f'{option} takes comma-separated numbers, got {text!r}.') from None


def _ints(text: str | None, option: str) -> list[int] | None:
    if text is None:
        return None
    try:
        return [int(v) for v in text.split(',')]
    except ValueError:
        raise ModelError(f'{option} takes comma-separated link numbers, got {text!r}.') \
            from None


def _run(args: argparse.Namespace) -> int:
    from gait_mechanics.chains import chain_text
    from gait_mechanics.description_file import check_physical, description_from_data
    from gait_mechanics.safe_yaml import parse_located

    out = Path(args.out)
    try:
        if out.exists() and not args.force:
            raise ModelError(f'{out}: exists; use --force to overwrite it.')
        text = chain_text(args.links, args.kind, lengths=_floats(args.lengths, '--lengths'),
                          masses=_floats(args.masses, '--masses'), frame=args.frame,
                          wheels=_ints(args.wheels, '--wheels'), system_id=args.id)
        data, located = parse_located(text, out)
        desc = description_from_data(data, located)
        check_physical(desc, located)
        try:
            out.write_text(text, encoding='utf-8')
        except OSError as exc:
            raise ModelError(f'{out}: cannot write: {exc.strerror or exc}.') from None
    except ModelError as exc:
        print(f'error: {str(exc).splitlines()[0]}', file=sys.stderr)
        return 2
    print(f'wrote {out}: {desc.id}, {args.links} links, base {",".join(desc.base_names)}; '
          f'check it with: gaitplan derive {out}')
    return 0


def register(subparsers: Any) -> None:
    """Add the ``new`` verb."""
    parser = subparsers.add_parser('new', help='write a description file of a system family',
                                   description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('family', choices=('chain',), help='the family (chain)')
    parser.add_argument('--links', type=int, required=True, metavar='N', help='number of links')
    parser.add_argument('--kind', choices=('floating', 'wheeled', 'viscous'), required=True)
    parser.add_argument('--lengths', metavar='L1,L2,...', help='link lengths')
    parser.add_argument('--masses', metavar='M1,M2,...', help='link masses')
    parser.add_argument('--frame', choices=('middle', 'centre-of-mass', 'head', 'tail'),
                        default='middle', help='where the body frame sits')
    parser.add_argument('--wheels', metavar='I,J,K', help='links with a wheel set (wheeled)')
    parser.add_argument('--id', default=None, help='system id (default <kind>_chain<N>)')
    parser.add_argument('--out', required=True, metavar='FILE', help='file to write')
    parser.add_argument('--force', action='store_true', help='overwrite an existing file')
    parser.set_defaults(func=_run)
