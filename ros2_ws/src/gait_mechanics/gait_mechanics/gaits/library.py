"""
The gait library of the dissertation, per system, with the thesis' claims.

Every entry records the gait, where it comes from (table, figure, section), the thesis'
claim (which fiber direction moves, with which sign, which directions stay zero), and whether
it is a *reconstruction*: a gait the text does not give (the polygons whose vertices exist
only in figures, the empty Tables 7.13 and 9.1, the Essboard gait of Fig. 8.10), designed by
the thesis' own rules (Section 6.2.1: same-signed regions, odd/even symmetry lines,
figure-eights) for the same stated purpose. Garbled entries follow
docs/errata.md (items cited per entry).

Claims are checked by :func:`claim_verdict` on a simulation result: the claimed direction
must dominate the motion (``measure`` 'net' = group coordinates after the cycles, 'zeta' =
body-frame integral of xi, erratum 7) with the claimed sign when the thesis states one, and
every direction listed in ``zero`` must stay below ``zero_rtol`` times the claimed one.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from gait_mechanics.errors import GaitError
from gait_mechanics.gaits.base import ExpressionGait, Gait
from gait_mechanics.gaits.piecewise import PolygonGait

__all__ = ['Claim', 'GaitSpec', 'claim_verdict', 'library', 'library_systems']

PI = math.pi


@dataclass(frozen=True)
class Claim:
    """
    What the thesis says a gait does.

    :param direction: the fiber coordinate that moves ('x', 'y', 'theta', 'alpha', ...).
    :param sign: +1 or -1 as stated, 0 when the thesis states no sign.
    :param zero: coordinates that stay (nearly) zero.
    :param zero_rtol: "nearly": |other| <= zero_rtol * |claimed| (or absolute 1e-9 when 0).
    :param measure: 'net' (group coordinates) or 'zeta' (body-frame integral of xi).
    :param gait_class: the class the thesis assigns ('kinematic', 'purely_dynamic',
        'kinodynamic').
    :param text: the thesis' words, shortened.
    """

    direction: str
    sign: int
    zero: tuple[str, ...] = ()
    zero_rtol: float = 0.05
    measure: str = 'net'
    gait_class: str = 'kinematic'
    text: str = ''


@dataclass(frozen=True)
class GaitSpec:
    """
    One library gait.

    :param system_id: catalog id.
    :param name: gait name ('phi1', 'PK_phi1', ...).
    :param description: one line.
    :param claim: the thesis' claim.
    :param source: where it comes from ('Table 7.2 row 1').
    :param reconstruction: True when designed here (the text does not give it).
    :param errata: errata.md items followed.
    :param gait: the gait.
    :param expected: 'holds', or the erratum that says why the printed claim fails.
    :param parameter_set: the model parameter set the gait is meant for (None = defaults).
    """

    system_id: str
    name: str
    description: str
    claim: Claim
    source: str
    reconstruction: bool
    errata: tuple[str, ...]
    gait: Gait
    expected: str = 'holds'
    parameter_set: str | None = None


def _expr(name: str, e: tuple[str, ...], description: str) -> ExpressionGait:
    return ExpressionGait(name=name, expressions=e, description=description)


def _poly(name: str, vertices: list[tuple[float, float]], description: str) -> PolygonGait:
    return PolygonGait(name=name, vertices=tuple(vertices), description=description)


def _floating_snake() -> list[GaitSpec]:
    sid = 'floating_snake'
    exact_xy = ('x', 'y')
    q = PI / 4
    return [
        GaitSpec(sid, 'phi1', 'ellipse in the negative region of F3',
                 Claim('theta', -1, exact_xy, 0.0, text='lies in the negative region of F3: '
                       'rotates clockwise; the COM does not move'),
                 'Table 7.2 row 1, Fig. 7.3', False, ('1',),
                 _expr('phi1', ('pi*(-1 + 2*cos(t) + sin(t))/4', 'pi*(1 + 2*cos(t) - sin(t))/4'),
                       'ellipse centred at (-pi/4, pi/4)')),
        GaitSpec(sid, 'phi2', 'figure-eight symmetric about l1 (F3 odd about l1)',
                 Claim('theta', -1, exact_xy, 0.0, text='figure-eight symmetric about l1: '
                       'non-zero negative orientation change'),
                 'Table 7.2 row 2, Fig. 7.4', False, ('12',),
                 _expr('phi2', ('-(pi*(sin(t) + sin(2*t)))/2', 'pi*(sin(t) - sin(2*t))/2'),
                       'figure-eight about the origin')),
        GaitSpec(sid, 'square', 'square in the negative region of F3, clockwise',
                 Claim('theta', -1, exact_xy, 0.0, text='square gait entirely in the negative '
                       'region of F3: rotates clockwise'),
                 'Fig. 7.5 (no vertices printed)', True, (),
                 _poly('square', [(-3 * q, 3 * q), (-q, 3 * q), (-q, q), (-3 * q, q)],
                       'clockwise square centred at (-pi/2, pi/2), half width pi/4, smooth '
                       'corners')),
    ]


def _rr_pivot() -> list[GaitSpec]:
    sid = 'rr_pivot'
    return [
        GaitSpec(sid, 'phi1', 'figure-eight whose loops straddle a2 = a1 (F1 odd about it)',
                 Claim('alpha', 0, ('beta', 'gamma'), 1e-6, 'zeta',
                       text='rotates only about the x axis'),
                 'Table 7.4 row 1, Fig. 7.8', False, ('5', '7'),
                 _expr('phi1', ('pi/2*(sin(t) + sin(2*t))', 'pi/2*(-sin(t) + sin(2*t))'),
                       'figure-eight centred at the origin')),
        GaitSpec(sid, 'phi2', 'figure-eight whose loops straddle a2 = -a1 (F2 odd about it)',
                 Claim('beta', 0, ('alpha', 'gamma'), 1e-6, 'zeta',
                       text='rotates only about the y axis'),
                 'Table 7.4 row 2 with erratum 7 (sign of sin t in alpha2 flipped)', False,
                 ('7',),
                 _expr('phi2', ('pi/4*(2*sin(t) + sin(2*t))', 'pi/4*(2*sin(t) - sin(2*t))'),
                       'figure-eight along a2 = a1')),
        GaitSpec(sid, 'phi3', 'loop on a2 = a1 away from the origin (F3 even about both lines)',
                 Claim('gamma', 0, ('alpha', 'beta'), 1e-6, 'zeta',
                       text='rotates only about the z axis'),
                 'Table 7.4 row 3 with erratum 7', False, ('7',),
                 _expr('phi3', ('pi/4*(2 + 2*sin(t) + sin(2*t))',
                                'pi/4*(2 + 2*sin(t) - sin(2*t))'),
                       'figure-eight centred at (pi/2, pi/2)')),
        GaitSpec(sid, 'phi2_printed', 'Table 7.4 row 2 exactly as printed',
                 Claim('beta', 0, ('alpha', 'gamma'), 1e-6, 'zeta',
                       text='rotates only about the y axis'),
                 'Table 7.4 row 2 as printed', False, ('7',),
                 _expr('phi2_printed', ('pi/4*(2*sin(t) + sin(2*t))',
                                        'pi/4*(-2*sin(t) + sin(2*t))'),
                       'as printed; straddles a2 = a1 like phi1'),
                 expected='fails: erratum 7 (rotates about x, not y)'),
        GaitSpec(sid, 'phi3_printed', 'Table 7.4 row 3 exactly as printed',
                 Claim('gamma', 0, ('alpha', 'beta'), 1e-6, 'zeta',
                       text='rotates only about the z axis'),
                 'Table 7.4 row 3 as printed', False, ('7',),
                 _expr('phi3_printed', ('pi/4*(2 + 2*sin(t) + sin(2*t))',
                                        'pi/4*(2 - 2*sin(t) + sin(2*t))'),
                       'as printed; straddles a2 = a1 like phi1'),
                 expected='fails: erratum 7 (rotates about x, not z)'),
    ]


def _pivoting_snake() -> list[GaitSpec]:
    sid = 'pivoting_snake'
    norm = '(sin(t)^10 + cos(t)^10)^(-1/10)'
    return [
        GaitSpec(sid, 'phi1', 'superellipse filling [0, pi]^2 (F >= 0), clockwise',
                 Claim('theta', 1, (), text='encloses a large volume in the positive region: '
                       'the robot rotates every cycle'),
                 'Table 7.5 (garbled) with erratum 8, Figs. 7.10-7.11', False, ('1', '8'),
                 _expr('phi1', (f'pi/2*(1 + sin(t)*{norm})', f'pi/2*(1 + cos(t)*{norm})'),
                       'path of pi/2 (1 + sin(t)^(1/5)), pi/2 (1 + cos(t)^(1/5)) with a smooth '
                       'time law')),
    ]


def _kinematic_snake() -> list[GaitSpec]:
    sid = 'kinematic_snake'
    k = 'pi*(9*sin(4.1594 + 2*t) {} 4*sin(2.0797 + t))/(18*sqrt(2))'
    return [
        GaitSpec(sid, 'phi1', 'ellipse symmetric about a1 = a2 (F1 even about it)',
                 Claim('x', 0, ('y', 'theta'), 0.1,
                       text='moves the snake only along x'),
                 'Table 7.6 row 1, Fig. 7.15', False, ('9', '10'),
                 _expr('phi1', ('pi/2 - 0.63778*cos(t) - 0.832148*sin(t)',
                                'pi/2 - 1.01344*cos(t) + 0.268663*sin(t)'),
                       'ellipse centred at (pi/2, pi/2)')),
        GaitSpec(sid, 'phi2', 'the same ellipse as phi1 started at another point',
                 Claim('y', 0, ('x', 'theta'), 0.05,
                       text='parallel parks: moves the snake only along y'),
                 'Table 7.6 row 2, Fig. 7.15', False, ('9', '10'),
                 _expr('phi2', ('pi/2 + 1.03919*cos(t) - 0.139003*sin(t)',
                                'pi/2 + 0.271378*cos(t) - 1.01271*sin(t)'),
                       'ellipse centred at (pi/2, pi/2)')),
        GaitSpec(sid, 'phi3', 'figure-eight symmetric about a1 = a2 (F3 odd about it)',
                 Claim('theta', 0, ('x', 'y'), 1e-6, 'zeta',
                       text='only rotates the robot'),
                 'Table 7.6 row 3, Fig. 7.15', False, ('9', '10'),
                 _expr('phi3', (f'pi/4*(2 + {k.format("+")})', f'pi/4*(2 + {k.format("-")})'),
                       'figure-eight centred at (pi/2, pi/2)')),
    ]


def _trikke() -> list[GaitSpec]:
    sid = 'trikke'
    return [
        GaitSpec(sid, 'phi1', 'oscillation about a1 = 0 (G1 > 0, odd point of G3)',
                 Claim('x', 0, (), gait_class='purely_dynamic',
                       text='translates the Trikke along x'),
                 'Table 7.7 row 1, Fig. 7.20', False, ('2', '3', '5'),
                 _expr('phi1', ('sin(t)',), 'a1 = sin t')),
        GaitSpec(sid, 'phi2', 'oscillation about a1 = 2 pi/3 (G3 > 0)',
                 Claim('theta', 0, (), gait_class='purely_dynamic',
                       text='rotates the Trikke'),
                 'Table 7.7 row 2, Fig. 7.21', False, ('2', '3', '5'),
                 _expr('phi2', ('2*pi/3 + pi/6*sin(t)',), 'a1 = 2 pi/3 + pi/6 sin t')),
    ]


def _purcell_swimmer() -> list[GaitSpec]:
    sid = 'purcell_swimmer'
    q = PI / 4
    return [
        GaitSpec(sid, 'circle', 'circle of radius pi/4 about the straight shape, '
                 'counter-clockwise',
                 Claim('x', 0, ('theta',), 0.0,
                       text='a loop about the straight shape swims, without turning'),
                 'Purcell (1977); Hatton and Choset (2013)', True, (),
                 _expr('circle', ('pi/4*cos(t)', 'pi/4*sin(t)'),
                       'alpha = pi/4 (cos t, sin t)')),
        GaitSpec(sid, 'square', "Purcell's square stroke: one joint at a time",
                 Claim('x', 0, ('theta',), 0.0,
                       text="Purcell's stroke: the swimmer advances without turning"),
                 'Purcell (1977), Fig. 8', True, (),
                 _poly('square', [(-q, -q), (q, -q), (q, q), (-q, q)],
                       'square of half width pi/4 about the straight shape, counter-clockwise, '
                       'one joint moving at a time')),
        GaitSpec(sid, 'reciprocal', 'reciprocal stroke: a segment traced forwards and back',
                 Claim('x', 0, gait_class='kinematic',
                       text='scallop theorem: a reciprocal stroke gives no net motion'),
                 'Purcell (1977), the scallop theorem', True, (),
                 _expr('reciprocal', ('pi/4*sin(t)', 'pi/8*sin(t)'),
                       'alpha = (pi/4, pi/8) sin t'),
                 expected='no net motion (the scallop theorem): the claimed direction does '
                          'not move, by design'),
    ]


def library_systems() -> tuple[str, ...]:
    """Return the ids of the systems that have library gaits."""
    return tuple(_BUILDERS)


def _mixed(sid: str) -> list[GaitSpec]:
    from gait_mechanics.gaits.library_mixed import mixed_library
    return mixed_library(sid)


_BUILDERS: dict[str, Any] = {
    'floating_snake': _floating_snake,
    'rr_pivot': _rr_pivot,
    'pivoting_snake': _pivoting_snake,
    'kinematic_snake': _kinematic_snake,
    'trikke': _trikke,
    'snakeboard': lambda: _mixed('snakeboard'),
    'vi_snakeboard': lambda: _mixed('vi_snakeboard'),
    'four_link_snake': lambda: _mixed('four_link_snake'),
    'purcell_swimmer': _purcell_swimmer,
}
_CACHE: dict[str, tuple[GaitSpec, ...]] = {}


def library(system_id: str) -> tuple[GaitSpec, ...]:
    """
    Return the library gaits of ``system_id``.

    :raises GaitError: for an unknown system (the message lists the known ones).
    """
    if system_id not in _BUILDERS:
        return _user_gaits(system_id)
    if system_id not in _CACHE:
        _CACHE[system_id] = tuple(_BUILDERS[system_id]())
    return _CACHE[system_id]


def _user_gaits(system: str) -> tuple[GaitSpec, ...]:
    """Return the gaits of a description file's system (its gait file beside it, if any)."""
    from gait_mechanics.errors import ModelError
    from gait_mechanics.gait_file import gait_file_path, load_gait_file
    from gait_mechanics.registry import load_system_description, resolve_system

    try:
        source = resolve_system(system)
        if source.builtin or source.path is None:
            raise ModelError(f'system {system!r} has no gait library.')
        gaits = gait_file_path(source.path)
        if not gaits.is_file():
            return ()
        return load_gait_file(gaits, load_system_description(system))
    except ModelError as exc:
        raise GaitError(str(exc).splitlines()[0]) from None


def claim_verdict(spec: GaitSpec, result: Any) -> tuple[bool, str]:
    """
    Check ``spec.claim`` against a simulation result (one with ``net``, ``zeta``).

    :returns: ``(holds, explanation)``.
    """
    claim = spec.claim
    coords = list(result.fiber_coordinates)
    values = np.asarray(result.zeta if claim.measure == 'zeta' else result.net, dtype=float)
    i = coords.index(claim.direction)
    main = float(values[i])
    problems = []
    if abs(main) < 1e-9:
        problems.append(f'{claim.direction} does not move ({main:.3g})')
    if claim.sign and np.sign(main) != claim.sign:
        problems.append(f'{claim.direction} has sign {int(np.sign(main)):+d}, claimed '
                        f'{claim.sign:+d}')
    for name in claim.zero:
        v = float(values[coords.index(name)])
        limit = claim.zero_rtol * abs(main) if claim.zero_rtol > 0 else 1e-9
        if abs(v) > limit:
            problems.append(f'{name} = {v:.3g} exceeds {limit:.3g}')
    if claim.gait_class and getattr(result, 'gait_type', claim.gait_class) != claim.gait_class:
        problems.append(f'class {result.gait_type}, claimed {claim.gait_class}')
    shown = ', '.join(f'{c}={v:+.4g}' for c, v in zip(coords, values, strict=True))
    if problems:
        return False, f'{claim.measure}: {shown}; ' + '; '.join(problems)
    return True, f'{claim.measure}: {shown}'
