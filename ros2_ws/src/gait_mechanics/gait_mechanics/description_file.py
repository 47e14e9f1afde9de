"""
System description files: one YAML file per system, read into a :class:`SystemDescription`.

The file holds what a catalog module holds (see ``examples/systems/*.yaml``)::

    id: my_snake                      # identifier, not a built-in id
    title: My snake
    section: ''                       # optional: where it comes from
    group: SE(2)                      # SE(2), SO(2) or SO(3)
    base: [alpha1, alpha2]            # shape variables, in order
    parameters:                       # name, default, unit, meaning (positive: default true)
      - {name: l, default: 1.0, unit: m, meaning: half link length}
    define:                           # optional helper expressions, in order
      c1: cos(alpha1)
    bodies:                           # mass, inertia about the COM, position, orientation
      - {name: rear, mass: m, inertia: m*l^2, position: [-l - l*c1, -l*sin(alpha1)],
         orientation: alpha1}
    wheels:                           # no-slip contact point and rolling direction
      - {name: rear, point: [-l, 0], direction: alpha1}
    drag:                             # viscous systems: slender links (resistive force theory)
      - {name: tail, length: 1/3, position: [..., ...], orientation: -alpha1, c: c,
         drag_ratio: drag_ratio}
    momentum_scaling: [0, 0, 1]       # or one expression, e.g. 1/sin(alpha1 - alpha2)
    joint_limits: [[-pi, pi], [-pi, pi]]
    parameter_sets: {robot: {l: 0.5}}
    notes: conventions

Every expression is a string (or a number) in the whitelist grammar of
:mod:`gait_mechanics.expr` in the base variables, the parameters and the ``define`` names; it
is never handed to ``eval`` or ``sympify``.  Spatial (SO(3)) bodies give ``inertia`` and
``orientation`` as 3x3 lists, or the orientation as ``{axis: x, angle: EXPR}``.

Every schema error is a :class:`DescriptionFileError` whose one-line message names the file,
the line, the key and what was expected; a physically impossible system (negative mass or
inertia at the defaults, no mass at all, non-positive drag, wheels that constrain the shape
itself or leave no motion) is refused with the reason.
"""

from __future__ import annotations

from collections.abc import Mapping
from fractions import Fraction
import math
import os
from pathlib import Path
import re
from typing import Any

import numpy as np
import sympy as sp

from gait_mechanics.description import (
    Body, DragLink, GROUP_NAMES, Parameter, symbol, SystemDescription, Wheel)
from gait_mechanics.errors import GaitError, ModelError
from gait_mechanics.expr import parse, to_sympy
from gait_mechanics.safe_yaml import Located, read_located, YamlFileError

__all__ = ['DescriptionFileError', 'check_physical', 'description_from_data',
           'load_description_file']

_ID = re.compile(r'[a-z][a-z0-9_]{0,63}\Z')
_TOP_KEYS = ('id', 'title', 'section', 'group', 'base', 'parameters', 'define', 'bodies',
             'wheels', 'drag', 'momentum_scaling', 'joint_limits', 'parameter_sets', 'notes')
_RESERVED = frozenset({'t', 'pi', 'e'})


class DescriptionFileError(ModelError):
    """A description file that breaks the schema or describes an impossible system."""


class _Reader:
    """Schema checks with the file and line of every value at hand."""

    def __init__(self, located: Located) -> None:
        self.loc = located
        self.names: dict[str, sp.Expr] = {}

    def fail(self, keys: tuple[Any, ...], message: str) -> DescriptionFileError:
        return DescriptionFileError(f'{self.loc.where(keys)}: {message}')

    def mapping(self, value: Any, keys: tuple[Any, ...], allowed: tuple[str, ...],
                required: tuple[str, ...] = ()) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(keys, f'expected a mapping, got {_kind(value)}.')
        for key in value:
            if key not in allowed:
                raise self.fail((*keys, key), f'unknown key {str(key)[:40]!r}; expected one of '
                                f'{", ".join(allowed)}.')
        for key in required:
            if key not in value:
                raise self.fail(keys, f'missing key {key!r}.')
        return value

    def sequence(self, value: Any, keys: tuple[Any, ...], what: str,
                 length: int | None = None) -> list[Any]:
        if not isinstance(value, list):
            raise self.fail(keys, f'expected a list of {what}, got {_kind(value)}.')
        if length is not None and len(value) != length:
            raise self.fail(keys, f'expected {length} {what}, got {len(value)}.')
        return value

    def text(self, value: Any, keys: tuple[Any, ...], what: str = 'a string') -> str:
        if not isinstance(value, str):
            raise self.fail(keys, f'expected {what}, got {_kind(value)}.')
        if len(value) > 2000:
            raise self.fail(keys, f'expected {what} of at most 2000 characters.')
        return value

    def name(self, value: Any, keys: tuple[Any, ...]) -> str:
        text = self.text(value, keys, 'a name')
        if not text.isidentifier() or not text.isascii():
            raise self.fail(keys, f'expected an identifier (letters, digits, _), got '
                            f'{text[:40]!r}.')
        if text in _RESERVED:
            raise self.fail(keys, f'the name {text!r} is reserved (t, pi, e).')
        return text

    def number(self, value: Any, keys: tuple[Any, ...]) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise self.fail(keys, f'expected a number, got {_kind(value)}.')
        if isinstance(value, str):
            expr = self.expr(value, keys, numeric=True)
            value = float(expr)
        value = float(value)
        if not math.isfinite(value):
            raise self.fail(keys, f'expected a finite number, got {value!r}.')
        return value

    def expr(self, value: Any, keys: tuple[Any, ...], *, numeric: bool = False) -> sp.Expr:
        """Parse an expression (string or number) with the whitelist parser."""
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise self.fail(keys, f'expected an expression (string or number), got '
                            f'{_kind(value)}.')
        if isinstance(value, (int, float)):
            if not math.isfinite(value):
                raise self.fail(keys, f'expected a finite number, got {value!r}.')
            frac = Fraction(str(value)) if isinstance(value, float) else Fraction(value)
            return sp.Rational(frac.numerator, frac.denominator)
        names = () if numeric else tuple(self.names)
        try:
            node = parse(value, names)
            out = to_sympy(node, {} if numeric else self.names)
        except GaitError as exc:
            first = str(exc).splitlines()[0].rstrip('.')
            raise self.fail(keys, f'bad expression: {first}.') from None
        if not isinstance(out, sp.Expr) or out.has(sp.Symbol('t', real=True)):
            raise self.fail(keys, f'expression {value[:60]!r} may not use t.')
        if out.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
            raise self.fail(keys, f'expression {value[:60]!r} is not finite.')
        return out

    def point(self, value: Any, keys: tuple[Any, ...], dims: tuple[int, ...]) -> tuple[Any, ...]:
        if not isinstance(value, list) or len(value) not in dims:
            want = ' or '.join(str(d) for d in dims)
            raise self.fail(keys, f'expected a list of {want} expressions, got '
                            f'{_kind(value)}.')
        return tuple(self.expr(v, (*keys, i)) for i, v in enumerate(value))

    def matrix(self, value: Any, keys: tuple[Any, ...]) -> sp.Matrix:
        rows = self.sequence(value, keys, 'rows (3x3)', 3)
        out = []
        for i, row in enumerate(rows):
            row = self.sequence(row, (*keys, i), 'expressions', 3)
            out.append([self.expr(v, (*keys, i, j)) for j, v in enumerate(row)])
        return sp.Matrix(out)

    def rotation(self, value: Any, keys: tuple[Any, ...]) -> sp.Matrix:
        if isinstance(value, dict):
            spec = self.mapping(value, keys, ('axis', 'angle'), ('axis', 'angle'))
            axis = spec['axis']
            if axis not in ('x', 'y', 'z'):
                raise self.fail((*keys, 'axis'), f'expected x, y or z, got {axis!r}.')
            q = self.expr(spec['angle'], (*keys, 'angle'))
            c, s = sp.cos(q), sp.sin(q)
            return {'x': sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
                    'y': sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
                    'z': sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]
        return self.matrix(value, keys)


def _kind(value: Any) -> str:
    if value is None:
        return 'nothing'
    if isinstance(value, bool):
        return f'the boolean {value}'
    if isinstance(value, (int, float)):
        return f'the number {value!r}'
    if isinstance(value, str):
        return f'the string {value[:40]!r}'
    if isinstance(value, list):
        return f'a list of {len(value)}'
    if isinstance(value, dict):
        return 'a mapping'
    return type(value).__name__


def description_from_data(data: Any, located: Located) -> SystemDescription:
    """
    Build the description from parsed YAML ``data`` (``located`` gives the lines).

    :raises DescriptionFileError: on any schema error (file, line, key, what was expected).
    """
    rd = _Reader(located)
    top = rd.mapping(data, (), _TOP_KEYS, ('id', 'group', 'base', 'parameters'))
    sid = rd.text(top['id'], ('id',), 'an id')
    if not _ID.match(sid):
        raise rd.fail(('id',), f'expected an id of lower-case letters, digits and _ '
                      f'(starting with a letter, at most 64), got {sid[:40]!r}.')
    title = rd.text(top.get('title', sid), ('title',))
    section = rd.text(top.get('section', ''), ('section',))
    group = top['group']
    if group not in GROUP_NAMES:
        raise rd.fail(('group',), f'unknown group {str(group)[:20]!r}; expected one of '
                      f'{", ".join(GROUP_NAMES)}.')
    base_names = [rd.name(v, ('base', i))
                  for i, v in enumerate(rd.sequence(top['base'], ('base',), 'names'))]
    if not base_names:
        raise rd.fail(('base',), 'expected at least one base variable.')
    params = []
    for i, item in enumerate(rd.sequence(top['parameters'], ('parameters',), 'parameters')):
        keys = ('parameters', i)
        spec = rd.mapping(item, keys, ('name', 'default', 'unit', 'meaning', 'positive'),
                          ('name', 'default'))
        pname = rd.name(spec['name'], (*keys, 'name'))
        default = rd.number(spec['default'], (*keys, 'default'))
        positive = spec.get('positive', True)
        if not isinstance(positive, bool):
            raise rd.fail((*keys, 'positive'), f'expected true or false, got {_kind(positive)}.')
        if positive and default <= 0:
            raise rd.fail((*keys, 'default'), f'parameter {pname} must be positive (or say '
                          f'positive: false), got {default!r}.')
        params.append(Parameter(pname, default, rd.text(spec.get('unit', ''), (*keys, 'unit')),
                                rd.text(spec.get('meaning', ''), (*keys, 'meaning')),
                                positive))
    names = base_names + [p.name for p in params]
    for i, n in enumerate(names):
        if n in names[:i]:
            where = ('base',) if i < len(base_names) else ('parameters', i - len(base_names))
            raise rd.fail(where, f'the name {n!r} is used twice.')
    rd.names = {n: symbol(n) for n in names}
    define = top.get('define', {})
    rd.mapping(define, ('define',), tuple(define) if isinstance(define, dict) else ())
    for dname, value in define.items():
        keys = ('define', dname)
        dname = rd.name(dname, keys)
        if dname in rd.names:
            raise rd.fail(keys, f'the name {dname!r} is already a base variable, parameter or '
                          'definition.')
        rd.names[dname] = rd.expr(value, keys)
    planar = group != 'SO(3)'
    bodies = []
    for i, item in enumerate(rd.sequence(top.get('bodies', []), ('bodies',), 'bodies')):
        keys = ('bodies', i)
        spec = rd.mapping(item, keys, ('name', 'mass', 'inertia', 'position', 'orientation'),
                          ('name', 'mass', 'position'))
        bname = rd.name(spec['name'], (*keys, 'name'))
        pos = rd.point(spec['position'], (*keys, 'position'), (2,) if planar else (3,))
        if planar:
            inertia = rd.expr(spec.get('inertia', 0), (*keys, 'inertia'))
            orient = rd.expr(spec.get('orientation', 0), (*keys, 'orientation'))
        else:
            inertia = (rd.matrix(spec['inertia'], (*keys, 'inertia')) if 'inertia' in spec
                       else sp.zeros(3, 3))
            orient = (rd.rotation(spec['orientation'], (*keys, 'orientation'))
                      if 'orientation' in spec else sp.eye(3))
        bodies.append(Body(bname, rd.expr(spec['mass'], (*keys, 'mass')), inertia, pos, orient))
    wheels = []
    for i, item in enumerate(rd.sequence(top.get('wheels', []), ('wheels',), 'wheels')):
        keys = ('wheels', i)
        spec = rd.mapping(item, keys, ('name', 'point', 'direction'),
                          ('name', 'point', 'direction'))
        wheels.append(Wheel(rd.name(spec['name'], (*keys, 'name')),
                            rd.point(spec['point'], (*keys, 'point'), (2,)),
                            rd.expr(spec['direction'], (*keys, 'direction'))))
    drag = []
    for i, item in enumerate(rd.sequence(top.get('drag', []), ('drag',), 'drag links')):
        keys = ('drag', i)
        spec = rd.mapping(item, keys, ('name', 'length', 'position', 'orientation', 'c',
                                       'drag_ratio'), ('name', 'length', 'position'))
        drag.append(DragLink(rd.name(spec['name'], (*keys, 'name')),
                             rd.expr(spec['length'], (*keys, 'length')),
                             rd.point(spec['position'], (*keys, 'position'), (2,)),
                             rd.expr(spec.get('orientation', 0), (*keys, 'orientation')),
                             rd.expr(spec.get('c', 1), (*keys, 'c')),
                             rd.expr(spec.get('drag_ratio', 2), (*keys, 'drag_ratio'))))
    if not bodies and not drag:
        raise rd.fail(('bodies',), 'expected at least one body (or drag links for a viscous '
                      'system).')
    if drag and (wheels or not planar):
        raise rd.fail(('drag',), 'a viscous system (drag links) needs a planar group and no '
                      'wheels.')
    if wheels and not planar:
        raise rd.fail(('wheels',), f'wheels need a planar group, got {group}.')
    scaling: Any = None
    if top.get('momentum_scaling') is not None:
        raw = top['momentum_scaling']
        if isinstance(raw, list):
            scaling = tuple(rd.expr(v, ('momentum_scaling', i)) for i, v in enumerate(raw))
        else:
            scaling = rd.expr(raw, ('momentum_scaling',))
    limits = None
    if top.get('joint_limits') is not None:
        rows = rd.sequence(top['joint_limits'], ('joint_limits',), 'pairs [low, high]',
                           len(base_names))
        limits = []
        for i, row in enumerate(rows):
            pair = rd.sequence(row, ('joint_limits', i), 'numbers [low, high]', 2)
            lo, hi = (rd.number(v, ('joint_limits', i, j)) for j, v in enumerate(pair))
            if lo >= hi:
                raise rd.fail(('joint_limits', i), f'expected low < high, got [{lo}, {hi}].')
            limits.append((lo, hi))
        limits = tuple(limits)
    sets: dict[str, dict[str, float]] = {}
    raw_sets = top.get('parameter_sets', {})
    rd.mapping(raw_sets, ('parameter_sets',), tuple(raw_sets) if isinstance(raw_sets, dict)
               else ())
    pnames = tuple(p.name for p in params)
    for set_name, overrides in raw_sets.items():
        keys = ('parameter_sets', set_name)
        rd.name(set_name, keys)
        rd.mapping(overrides, keys, pnames)
        sets[set_name] = {k: rd.number(v, (*keys, k)) for k, v in overrides.items()}
    notes = rd.text(top.get('notes', ''), ('notes',))
    try:
        desc = SystemDescription(
            id=sid, title=title, section=section, group=group,
            base=tuple(symbol(n) for n in base_names), parameters=tuple(params),
            bodies=tuple(bodies), wheels=tuple(wheels), joint_limits=limits,
            parameter_sets=sets, momentum_scaling=scaling, notes=notes, drag=tuple(drag))
    except ModelError as exc:
        raise DescriptionFileError(f'{located.where(())}: {exc}') from None
    return desc


def _sample(desc: SystemDescription, expr: sp.Expr, values: Mapping[str, float],
            shapes: np.ndarray) -> np.ndarray:
    subs = {symbol(k): v for k, v in values.items()}
    fn = sp.lambdify(desc.base, expr.xreplace(subs), 'numpy')
    with np.errstate(all='ignore'):
        return np.broadcast_to(np.asarray(fn(*shapes), dtype=float), shapes.shape[1:])


def check_physical(desc: SystemDescription, located: Located | None = None) -> None:
    """
    Refuse an impossible system (at the default parameters and random shapes).

    - a body with negative mass or (planar) negative inertia, or no mass at all;
    - a drag link whose length, c or drag_ratio is not positive;
    - wheels whose constraints restrict the shape itself (more independent constraints than
      the fiber dimension) or leave the system no motion.

    :raises DescriptionFileError: naming the reason (and the file when ``located`` is given).
    """
    from gait_mechanics.reduction.core import _generic_rank
    from gait_mechanics.reduction.kinematics import constraint_rows, fiber_dim

    where = located.where if located is not None else (lambda keys: f'system {desc.id}')
    values = desc.default_parameters()
    shapes = np.random.default_rng(5).uniform(-3.0, 3.0, (len(desc.base), 16))
    total = 0.0
    for i, body in enumerate(desc.bodies):
        mass = _sample(desc, body.mass, values, shapes)
        if np.any(mass < 0):
            raise DescriptionFileError(f'{where(("bodies", i, "mass"))}: impossible system: '
                                       f'body {body.name} has negative mass '
                                       f'{float(mass.min()):g} at the default parameters.')
        total += float(mass.max())
        if not body.spatial:
            inertia = _sample(desc, body.inertia, values, shapes)
            if np.any(inertia < 0):
                raise DescriptionFileError(
                    f'{where(("bodies", i, "inertia"))}: impossible system: body {body.name} '
                    f'has negative inertia {float(inertia.min()):g} at the defaults.')
    if desc.bodies and not desc.drag and total <= 0:
        raise DescriptionFileError(f'{where(("bodies",))}: impossible system: no body has a '
                                   'positive mass at the default parameters.')
    for i, link in enumerate(desc.drag):
        for attr in ('length', 'c', 'drag_ratio'):
            v = _sample(desc, getattr(link, attr), values, shapes)
            if not np.all(v > 0):
                raise DescriptionFileError(
                    f'{where(("drag", i, attr))}: impossible system: drag link {link.name} '
                    f'needs a positive {attr}, got {float(v.min()):g} at the defaults.')
    if desc.wheels:
        lfib = fiber_dim(desc.group)
        w_xi, w_r = constraint_rows(desc, trig=False)
        symbols = desc.base + tuple(p.symbol for p in desc.parameters)
        k = _generic_rank(w_xi, symbols)
        full = _generic_rank(w_xi.row_join(w_r), symbols)
        n = len(desc.wheels)
        if full > k:
            raise DescriptionFileError(
                f'{where(("wheels",))}: impossible system: {n} wheel sets give {full} '
                f'independent constraints, more than the {k} the fiber directions can take, so '
                f'they constrain the shape itself; the fiber {desc.group} allows at most '
                f'{lfib} independent wheel sets.')
        if full < n:
            raise DescriptionFileError(
                f'{where(("wheels",))}: impossible system: {n} wheel sets give only {full} '
                'independent constraints; remove the redundant ones.')


def load_description_file(path: str | os.PathLike[str], *, check: bool = True
                          ) -> SystemDescription:
    """
    Read a description file (safe YAML, whitelist expressions) and return the description.

    :param check: also refuse physically impossible systems (:func:`check_physical`).
    :raises DescriptionFileError: one line naming the file, the line, the key, the problem.
    """
    try:
        data, located = read_located(Path(path))
    except YamlFileError as exc:
        raise DescriptionFileError(str(exc)) from None
    desc = description_from_data(data, located)
    if check:
        check_physical(desc, located)
    return desc
