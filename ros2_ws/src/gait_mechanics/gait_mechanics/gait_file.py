"""
Gait files: the library gaits of a user's system, in a YAML file beside its description.

For the description ``robots/snake5.yaml`` the gait file is ``robots/snake5.gaits.yaml``::

    system: snake5                    # the description's id
    gaits:
      - name: wave                    # one expression in t per base variable (whitelist)
        description: travelling wave
        expressions: ['pi/4*sin(t)', 'pi/4*sin(t - pi/2)', ...]
        period: 6.283185307179586     # optional, seconds per cycle (default 2 pi)
        moves: x                      # optional: the fiber direction it is meant to move
      - name: box                     # polygon: corners of m values (numbers or constants)
        polygon: [[-pi/4, -pi/4], [pi/4, -pi/4], [pi/4, pi/4], [-pi/4, pi/4]]
      - name: lobe                    # Fourier: a0 (m), a and b (m rows of harmonics)
        fourier: {a0: [0, 0], a: [[0.5], [0]], b: [[0], [0.5]]}

Expressions may use the system's parameter names (at their default values), ``t``, ``pi`` and
``e``; nothing is executed.  Schema errors name the file, line and key.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from gait_mechanics.description_file import _Reader, DescriptionFileError
from gait_mechanics.errors import GaitError
from gait_mechanics.safe_yaml import read_located, YamlFileError

__all__ = ['gait_file_path', 'load_gait_file']

_GAIT_KEYS = ('name', 'description', 'expressions', 'polygon', 'fourier', 'period', 'moves')


def gait_file_path(description_path: Path) -> Path:
    """Return the gait file beside a description file (``X.yaml`` -> ``X.gaits.yaml``)."""
    path = Path(description_path)
    return path.with_name(path.name.rsplit('.', 1)[0] + '.gaits.yaml')


def _fail(reader: _Reader, keys: tuple[Any, ...], message: str) -> GaitError:
    return GaitError(f'{reader.loc.where(keys)}: {message}')


def load_gait_file(path: Path, description: Any) -> tuple[Any, ...]:
    """
    Return the :class:`~gait_mechanics.gaits.GaitSpec` entries of a gait file.

    :raises GaitError: unreadable file, schema error, a gait that does not close.
    """
    from gait_mechanics.gaits.base import check_period, ExpressionGait, FourierGait
    from gait_mechanics.gaits.library import Claim, GaitSpec
    from gait_mechanics.gaits.piecewise import PolygonGait
    from gait_mechanics.lie import group_by_name

    try:
        data, located = read_located(path)
    except YamlFileError as exc:
        raise GaitError(str(exc)) from None
    rd = _Reader(located)
    m = len(description.base)
    fiber = group_by_name(description.group).coordinates
    try:
        top = rd.mapping(data, (), ('system', 'gaits'), ('system', 'gaits'))
        if top['system'] != description.id:
            raise _fail(rd, ('system',), f'expected the id {description.id!r} of the '
                        f'description beside it, got {str(top["system"])[:40]!r}.')
        values = description.default_parameters()
        specs = []
        names: set[str] = set()
        for i, item in enumerate(rd.sequence(top['gaits'], ('gaits',), 'gaits')):
            keys = ('gaits', i)
            spec = rd.mapping(item, keys, _GAIT_KEYS, ('name',))
            name = rd.name(spec['name'], (*keys, 'name'))
            if name in names:
                raise _fail(rd, (*keys, 'name'), f'the gait name {name!r} is used twice.')
            names.add(name)
            text = rd.text(spec.get('description', ''), (*keys, 'description'))
            kinds = [k for k in ('expressions', 'polygon', 'fourier') if k in spec]
            if len(kinds) != 1:
                raise _fail(rd, keys, 'expected exactly one of expressions, polygon, fourier.')
            kind = kinds[0]
            period = 2 * math.pi
            if 'period' in spec:
                try:
                    period = check_period(rd.number(spec['period'], (*keys, 'period')))
                except GaitError as exc:
                    raise _fail(rd, (*keys, 'period'), str(exc).splitlines()[0]) from None
            try:
                if kind == 'expressions':
                    exprs = rd.sequence(spec[kind], (*keys, kind), 'expressions', m)
                    for j, e in enumerate(exprs):
                        rd.text(e, (*keys, kind, j), 'an expression string')
                    gait = ExpressionGait(name=name, description=text, expressions=tuple(exprs),
                                          values=tuple(sorted(values.items())), period=period)
                elif kind == 'polygon':
                    rows = rd.sequence(spec[kind], (*keys, kind), 'corners')
                    verts = tuple(
                        tuple(rd.number(v, (*keys, kind, j, q)) for q, v in enumerate(
                            rd.sequence(row, (*keys, kind, j), 'values', m)))
                        for j, row in enumerate(rows))
                    if len(verts) < 3:
                        raise _fail(rd, (*keys, kind), 'expected at least 3 corners.')
                    gait = PolygonGait(name=name, description=text, vertices=verts,
                                       period=period)
                else:
                    f = rd.mapping(spec[kind], (*keys, kind), ('a0', 'a', 'b'), ('a0', 'a', 'b'))
                    a0 = tuple(rd.number(v, (*keys, kind, 'a0', j)) for j, v in
                               enumerate(rd.sequence(f['a0'], (*keys, kind, 'a0'), 'values', m)))
                    ab = []
                    for key in ('a', 'b'):
                        rows = rd.sequence(f[key], (*keys, kind, key), 'rows', m)
                        ab.append(tuple(tuple(rd.number(v, (*keys, kind, key, j, q))
                                              for q, v in enumerate(
                                                  rd.sequence(row, (*keys, kind, key, j),
                                                              'coefficients')))
                                        for j, row in enumerate(rows)))
                    gait = FourierGait(name=name, description=text, a0=a0, a=ab[0], b=ab[1],
                                       period=period)
                gait.check_closed()
            except GaitError as exc:
                if str(exc).startswith(str(path)):
                    raise
                first = str(exc).splitlines()[0]
                raise _fail(rd, (*keys, kind), first) from None
            moves = spec.get('moves', fiber[0])
            if moves not in fiber:
                raise _fail(rd, (*keys, 'moves'), f'expected one of {", ".join(fiber)}, got '
                            f'{str(moves)[:20]!r}.')
            specs.append(GaitSpec(description.id, name, text or kind,
                                  Claim(str(moves), 0, text='user gait'), str(path), False, (),
                                  gait, parameter_set=None))
    except DescriptionFileError as exc:
        raise GaitError(str(exc)) from None
    return tuple(specs)
