"""
System descriptions: rigid bodies, wheels, fiber group, base variables and parameters.

A :class:`SystemDescription` is everything the reduction (:mod:`gait_mechanics.reduction`)
needs to derive a system's reduced equations; nothing derived (mass matrix, connection,
momentum) is typed in.  All geometry is given *relative to the fiber frame at g = e*: a body
at ``position`` with ``orientation`` sits, in the inertial frame, at ``g * (position,
orientation)``.  Expressions are sympy expressions in the base symbols and the parameter
symbols, both made with :func:`symbol`.

Planar fibers (SE(2), SO(2)): ``Body.position`` is a 2-tuple, ``Body.inertia`` a scalar (about
the body's own centre of mass, z axis) and ``Body.orientation`` a scalar angle.  Spatial fiber
(SO(3)): ``position`` is a 3-tuple, ``inertia`` a 3x3 sympy Matrix in the body's own frame and
``orientation`` a 3x3 sympy rotation Matrix relative to the fiber frame.

A :class:`Wheel` (or skate) is a planar contact point and a rolling-direction angle; its
no-slip condition is that the contact point's velocity perpendicular to the rolling direction
vanishes (a Pfaffian constraint, Section 3.3 of the dissertation).

``momentum_scaling`` fixes the normalisation of the momentum row(s) Omega of a mixed system
(the dissertation normalises Omega; errata.md, "Mixed and purely dynamic systems"):

- ``None``: Omega is the canonical null-space row ``Omega_j = det[e_j; w_1; ...; w_k]`` of
  the constraint rows ``w_i`` (wheel order; for l = 3 this is ``w_1 x w_2``);
- a tuple of l expressions ``c``: Omega is scaled so that ``c . Omega = 1`` (the thesis'
  "third component 1" of the Trikke and the snakeboard is ``c = (0, 0, 1)``);
- a single expression ``s``: Omega = s times the canonical row (the VI snakeboard's
  ``Omega = (w_1 x w_2) / sin(alpha1 - alpha2)`` is ``s = 1 / sin(alpha1 - alpha2)``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
import hashlib
import math
from typing import Any

import sympy as sp

from gait_mechanics.cache import CODE_VERSION
from gait_mechanics.errors import ModelError
from gait_mechanics.parameters import resolve_parameters
from gait_mechanics.symbolic import as_expr

__all__ = [
    'CODE_VERSION',
    'GROUP_NAMES',
    'Body',
    'DragLink',
    'Parameter',
    'SystemDescription',
    'Wheel',
    'symbol',
]

#: Fiber groups a description may use.
GROUP_NAMES: tuple[str, ...] = ('SE(2)', 'SO(2)', 'SO(3)')


def symbol(name: str) -> sp.Symbol:
    """
    Return the canonical sympy Symbol for a base variable or parameter called ``name``.

    All symbols are real; the same name always gives the same symbol, so descriptions,
    the reduction and the tests can build expressions independently.
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise ModelError(f'symbol name must be an identifier, got {name!r}.')
    return sp.Symbol(name, real=True)


def _expr(value: Any, what: str) -> sp.Expr:
    """Convert a number or sympy object to a sympy expression (never parses strings)."""
    return as_expr(value, what)


def _matrix(value: Any, what: str, shape: tuple[int, int]) -> sp.ImmutableMatrix:
    if isinstance(value, str):
        raise ModelError(f'{what} must be a sympy Matrix, got the string {value!r}.')
    try:
        if isinstance(value, sp.MatrixBase):
            mat = sp.ImmutableMatrix(value)
        else:  # entries one by one: the Matrix constructor would parse strings
            mat = sp.ImmutableMatrix([[as_expr(v, f'{what} entry') for v in row]
                                      for row in value])
    except ModelError:
        raise
    except (TypeError, ValueError, sp.SympifyError) as exc:
        raise ModelError(f'{what} must be a {shape[0]}x{shape[1]} matrix, got {value!r}.') \
            from exc
    if mat.shape != shape:
        raise ModelError(f'{what} must be {shape[0]}x{shape[1]}, got shape {mat.shape}.')
    return mat


@dataclass(frozen=True)
class Parameter:
    """A named physical parameter with the thesis' (or errata.md's) default value."""

    name: str
    default: float
    unit: str = ''
    description: str = ''
    #: The value must be > 0 (masses, lengths, inertias).
    positive: bool = True

    def __post_init__(self) -> None:
        symbol(self.name)
        value = float(self.default)
        if not math.isfinite(value):
            raise ModelError(f'parameter {self.name} default must be finite, got '
                             f'{self.default!r}.')
        if self.positive and value <= 0:
            raise ModelError(f'parameter {self.name} default must be positive, got '
                             f'{self.default!r}.')
        object.__setattr__(self, 'default', value)

    @property
    def symbol(self) -> sp.Symbol:
        """Return the sympy symbol of this parameter."""
        return symbol(self.name)


@dataclass(frozen=True)
class Body:
    """
    A rigid body of the system, relative to the fiber frame at g = e.

    :param name: label of the body.
    :param mass: mass (expression).
    :param inertia: scalar (planar) or 3x3 Matrix in the body frame (spatial), about the COM.
    :param position: COM position, 2-tuple (planar) or 3-tuple (spatial).
    :param orientation: angle (planar) or 3x3 rotation Matrix (spatial) of the body frame.
    """

    name: str
    mass: Any
    inertia: Any
    position: tuple[Any, ...]
    orientation: Any

    def __post_init__(self) -> None:
        object.__setattr__(self, 'mass', _expr(self.mass, f'body {self.name} mass'))
        pos = tuple(_expr(p, f'body {self.name} position') for p in self.position)
        if len(pos) not in (2, 3):
            raise ModelError(f'body {self.name} position must have 2 or 3 components, got '
                             f'{self.position!r}.')
        object.__setattr__(self, 'position', pos)
        if len(pos) == 2:
            object.__setattr__(self, 'inertia', _expr(self.inertia, f'body {self.name} inertia'))
            object.__setattr__(self, 'orientation',
                               _expr(self.orientation, f'body {self.name} orientation'))
        else:
            object.__setattr__(self, 'inertia',
                               _matrix(self.inertia, f'body {self.name} inertia', (3, 3)))
            object.__setattr__(self, 'orientation',
                               _matrix(self.orientation, f'body {self.name} orientation',
                                       (3, 3)))

    @property
    def spatial(self) -> bool:
        """Return True for a spatial body (3-D position)."""
        return len(self.position) == 3

    def expressions(self) -> tuple[sp.Basic, ...]:
        """Return every sympy expression of the body (for hashing and symbol checks)."""
        items: list[sp.Basic] = [self.mass, *self.position]
        for value in (self.inertia, self.orientation):
            if isinstance(value, sp.MatrixBase):
                items.extend(value)
            else:
                items.append(value)
        return tuple(items)


@dataclass(frozen=True)
class Wheel:
    """
    A wheel or skate: no slip perpendicular to its rolling direction.

    :param name: label.
    :param point: planar contact point (2-tuple) in the fiber frame at g = e.
    :param direction: rolling-direction angle relative to the fiber frame's x axis.
    """

    name: str
    point: tuple[Any, ...]
    direction: Any

    def __post_init__(self) -> None:
        pt = tuple(_expr(p, f'wheel {self.name} point') for p in self.point)
        if len(pt) != 2:
            raise ModelError(f'wheel {self.name} point must have 2 components, got '
                             f'{self.point!r}.')
        object.__setattr__(self, 'point', pt)
        object.__setattr__(self, 'direction',
                           _expr(self.direction, f'wheel {self.name} direction'))

    def expressions(self) -> tuple[sp.Basic, ...]:
        """Return every sympy expression of the wheel."""
        return (*self.point, self.direction)


@dataclass(frozen=True)
class DragLink:
    """
    A slender link of a viscous (low-Reynolds-number) system, after resistive force theory.

    Drag per unit length is ``c`` along the link and ``drag_ratio * c`` across it; a link of
    length l then resists a velocity (u along, v across, omega) of its centre, in its own
    frame, with the force and torque ``-diag(c l, drag_ratio c l, drag_ratio c l^3/12)
    (u, v, omega)`` (the torque about the centre integrates the lateral drag of
    ``omega * s`` over s in [-l/2, l/2]).

    :param name: label.
    :param length: link length (expression).
    :param position: planar position of the link centre in the fiber frame at g = e.
    :param orientation: angle of the link's axis relative to the fiber frame's x axis.
    :param c: longitudinal drag coefficient per unit length (expression).
    :param drag_ratio: lateral over longitudinal drag coefficient (expression).
    """

    name: str
    length: Any
    position: tuple[Any, ...]
    orientation: Any
    c: Any = 1
    drag_ratio: Any = 2

    def __post_init__(self) -> None:
        for attr in ('length', 'orientation', 'c', 'drag_ratio'):
            object.__setattr__(self, attr, _expr(getattr(self, attr),
                                                 f'drag link {self.name} {attr}'))
        pos = tuple(_expr(p, f'drag link {self.name} position') for p in self.position)
        if len(pos) != 2:
            raise ModelError(f'drag link {self.name} position must have 2 components, got '
                             f'{self.position!r}.')
        object.__setattr__(self, 'position', pos)

    def expressions(self) -> tuple[sp.Basic, ...]:
        """Return every sympy expression of the link."""
        return (self.length, *self.position, self.orientation, self.c, self.drag_ratio)


@dataclass(frozen=True)
class SystemDescription:
    """
    A mechanical system on a trivial principal bundle Q = G x M (Chapter 3).

    :param id: catalog id (``floating_snake``, ...).
    :param title: human-readable name.
    :param section: dissertation section (e.g. '7.1.1').
    :param group: fiber group name, one of :data:`GROUP_NAMES`.
    :param base: base (shape) symbols in the thesis' order.
    :param parameters: the named parameters.
    :param bodies: the rigid bodies.
    :param wheels: the wheels or skates (planar fibers only).
    :param joint_limits: optional (low, high) per base variable, radians.
    :param parameter_sets: named parameter overrides (set name -> parameter -> value).
    :param momentum_scaling: normalisation of Omega (module docstring).
    :param notes: conventions chosen, errata followed.
    :param drag: the slender links of a viscous (drag-dominated, inertia-free) system; when
        given, the total drag force and torque vanish at every instant instead of the
        momentum (planar fibers, no wheels; bodies are then optional and do not enter A).
    """

    id: str
    title: str
    section: str
    group: str
    base: tuple[sp.Symbol, ...]
    parameters: tuple[Parameter, ...]
    bodies: tuple[Body, ...]
    wheels: tuple[Wheel, ...] = ()
    joint_limits: tuple[tuple[float, float], ...] | None = None
    parameter_sets: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    momentum_scaling: Any = None
    notes: str = ''
    drag: tuple[DragLink, ...] = ()

    def __post_init__(self) -> None:
        if self.group not in GROUP_NAMES:
            raise ModelError(f'group must be one of {", ".join(GROUP_NAMES)}, got '
                             f'{self.group!r}.')
        object.__setattr__(self, 'base', tuple(self.base))
        object.__setattr__(self, 'parameters', tuple(self.parameters))
        object.__setattr__(self, 'bodies', tuple(self.bodies))
        object.__setattr__(self, 'wheels', tuple(self.wheels))
        object.__setattr__(self, 'drag', tuple(self.drag))
        if not self.base:
            raise ModelError(f'system {self.id}: base must have at least one variable.')
        for s in self.base:
            if not isinstance(s, sp.Symbol) or s != symbol(s.name):
                raise ModelError(f'system {self.id}: base variable {s!r} must be made with '
                                 'description.symbol(name).')
        names = [s.name for s in self.base] + [p.name for p in self.parameters]
        if len(set(names)) != len(names):
            raise ModelError(f'system {self.id}: base and parameter names must be unique, got '
                             f'{names!r}.')
        if not self.bodies and not self.drag:
            raise ModelError(f'system {self.id}: at least one body is needed.')
        if self.drag and (self.group == 'SO(3)' or self.wheels):
            raise ModelError(f'system {self.id}: a viscous system (drag links) needs a planar '
                             f'fiber and no wheels, got {self.group} with '
                             f'{len(self.wheels)} wheels.')
        spatial = self.group == 'SO(3)'
        for body in self.bodies:
            if body.spatial != spatial:
                raise ModelError(f'system {self.id}: body {body.name} must be '
                                 f'{"spatial" if spatial else "planar"} for group '
                                 f'{self.group}.')
        if self.wheels and spatial:
            raise ModelError(f'system {self.id}: wheels need a planar fiber, got '
                             f'{self.group}.')
        scaling = self.momentum_scaling
        if scaling is not None:
            if isinstance(scaling, (tuple, list)):
                scaling = tuple(_expr(c, f'system {self.id} momentum_scaling') for c in scaling)
            else:
                scaling = _expr(scaling, f'system {self.id} momentum_scaling')
            object.__setattr__(self, 'momentum_scaling', scaling)
        allowed = set(self.base) | {p.symbol for p in self.parameters}
        for expr in self.expressions():
            extra = expr.free_symbols - allowed
            if extra:
                raise ModelError(f'system {self.id}: expression {expr} uses undeclared symbols '
                                 f'{sorted(str(s) for s in extra)}.')
        if self.joint_limits is not None:
            limits = tuple((float(lo), float(hi)) for lo, hi in self.joint_limits)
            if len(limits) != len(self.base) or any(lo >= hi for lo, hi in limits):
                raise ModelError(f'system {self.id}: joint_limits must give low < high for each '
                                 f'base variable, got {self.joint_limits!r}.')
            object.__setattr__(self, 'joint_limits', limits)
        sets = {}
        for set_name, overrides in dict(self.parameter_sets).items():
            sets[str(set_name)] = dict(overrides)
            self.resolve_parameters(overrides)
        object.__setattr__(self, 'parameter_sets', sets)

    # -- convenience ----------------------------------------------------------------------
    @property
    def base_names(self) -> tuple[str, ...]:
        """Return the names of the base variables, in order."""
        return tuple(s.name for s in self.base)

    @property
    def viscous(self) -> bool:
        """Return True for a drag-dominated system (drag links given)."""
        return bool(self.drag)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Return the names of the parameters, in order."""
        return tuple(p.name for p in self.parameters)

    def expressions(self) -> tuple[sp.Basic, ...]:
        """Return every sympy expression of the description."""
        out: list[sp.Basic] = []
        for body in self.bodies:
            out.extend(body.expressions())
        for wheel in self.wheels:
            out.extend(wheel.expressions())
        for link in self.drag:
            out.extend(link.expressions())
        scaling = self.momentum_scaling
        if isinstance(scaling, tuple):
            out.extend(scaling)
        elif scaling is not None:
            out.append(scaling)
        return tuple(out)

    def default_parameters(self) -> dict[str, float]:
        """Return the default value of every parameter."""
        return {p.name: p.default for p in self.parameters}

    def resolve_parameters(self, params: Mapping[str, float] | None = None,
                           parameter_set: str | None = None) -> dict[str, float]:
        """
        Return the full parameter dict: defaults, then a named set, then explicit values.

        :param params: overrides (name -> value).
        :param parameter_set: name of one of :attr:`parameter_sets`.
        :raises ModelError: on an unknown set or parameter, a non-finite value or a
            non-positive value of a positive parameter.
        """
        return resolve_parameters(self.id, self.default_parameters(),
                                  {p.name: p.positive for p in self.parameters},
                                  self.parameter_sets, params, parameter_set)

    def fingerprint(self) -> str:
        """Return a sha256 hex digest of everything that determines the derivation."""
        h = hashlib.sha256()
        parts: list[str] = [CODE_VERSION, self.id, self.group,
                            repr(self.base_names), repr(self.parameter_names)]
        for body in self.bodies:
            parts.append('body:' + body.name)
            parts.extend(sp.srepr(e) for e in body.expressions())
        for wheel in self.wheels:
            parts.append('wheel:' + wheel.name)
            parts.extend(sp.srepr(e) for e in wheel.expressions())
        for link in self.drag:
            parts.append('drag:' + link.name)
            parts.extend(sp.srepr(e) for e in link.expressions())
        scaling = self.momentum_scaling
        kind = 'tuple' if isinstance(scaling, tuple) else type(scaling).__name__
        parts.append('scaling:' + kind)
        if isinstance(scaling, tuple):
            parts.extend(sp.srepr(e) for e in scaling)
        elif scaling is not None:
            parts.append(sp.srepr(scaling))
        for part in parts:
            h.update(part.encode())
            h.update(b'\x00')
        return h.hexdigest()
