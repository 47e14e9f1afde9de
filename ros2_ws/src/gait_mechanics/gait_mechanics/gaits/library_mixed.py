"""
Library gaits of the mixed systems (7.4.1, 7.4.2, Ch. 8) and the four-link snake (9.1).

Reconstructions (marked so in the library) and how they were designed:

- Snakeboard PK phi1-phi3 (Table 7.8: vertices only in Fig. 7.25; erratum 11). rho_dot =
  J_r cos(a1) a1_dot a2_dot (erratum 7) vanishes when one base variable is held, so every
  rectilinear polygon (edges alternately along a1 and a2) is an exact integral curve of the
  rho = 0 distribution. phi1: the rectangle |a1| <= pi/4 of the thesis; phi3: two rectangles
  on either side of a1 = 0 traversed in opposite senses (F1 even and F3 odd in a1); phi2: a
  y motion by the commutator of rotating and translating loops, as the thesis explains y
  motion on SE(2).
- VI snakeboard PK phi1-phi3 (Table 7.12: vertices only in Fig. 7.34; erratum 20): closed
  rho = 0 integral curves (:class:`KinematicGait`; near the origin they are the nearly
  diagonal curves of Fig. 7.34). phi1: a loop about the origin (symmetric about both
  diagonals: F2, F3 cancel); phi2/phi3: figure-eights of two loops mirrored across
  a1 = -a2 / a1 = a2 with opposite senses (errata 17: F2 odd about a1 = -a2, F3 odd about
  a1 = a2).
- VI snakeboard PD phi1-phi3 (Table 7.13 body missing; erratum 20): zero-area retraced curves
  by the rules of Section 6.2.2; G1 is even about both symmetry lines, so the x part of
  I_DYN cannot be cancelled by symmetry and PD phi2/phi3 move along x as well.
- Ch. 8 robot gaits (Table 8.1, errata 22-24) with the 'ch8_robot' parameter set: row 1 as
  printed, row 2 as the exact rho = 0 loops of PK phi2 (the thesis used the straight-line
  polygon through their corners), row 3 = KD phi3 with erratum 19, and an Essboard-like thin
  loop about a1 = a2 (Fig. 8.10 gives no formula; erratum 24).
- Four-link snake phi1, phi2 (Table 9.1 empty; erratum 11): a small circle in the positive
  regions of the three height functions, and a figure-eight through the origin (the common
  zero of all F_3^{jk}) whose loops lie in regions of opposite sign.
"""

from __future__ import annotations

import math

from gait_mechanics.errors import GaitError
from gait_mechanics.gaits.base import ExpressionGait
from gait_mechanics.gaits.kinematic import KinematicGait
from gait_mechanics.gaits.library import Claim, GaitSpec
from gait_mechanics.gaits.piecewise import PolygonGait

__all__ = ['mixed_library']

PI = math.pi


def _expr(name: str, e: tuple[str, ...], description: str) -> ExpressionGait:
    return ExpressionGait(name=name, expressions=e, description=description)


def _poly(name: str, vertices: list[tuple[float, ...]], description: str) -> PolygonGait:
    return PolygonGait(name=name, vertices=tuple(vertices), description=description)


def _snakeboard() -> list[GaitSpec]:
    sid = 'snakeboard'
    q = PI / 4
    b = PI / 2
    return [
        GaitSpec(sid, 'PK_phi1', 'rectangle |a1| <= pi/4, |a2| <= pi/2 on integral lines',
                 Claim('x', 0, ('y', 'theta'), 1e-6, 'zeta', 'kinematic',
                       text='rho = 0 throughout; net motion along x'),
                 'Table 7.8 row 1 (vertices in Fig. 7.25 only)', True, ('7', '11'),
                 _poly('PK_phi1', [(-q, -b), (q, -b), (q, b), (-q, b)],
                       'rectangle centred at the origin, edges along a1 or a2 only')),
        GaitSpec(sid, 'PK_phi2', 'commutator of a rotating and a translating loop',
                 Claim('y', 0, (), 0.0, 'net', 'kinematic',
                       text='rho = 0 throughout; moves the board along y'),
                 'Table 7.8 row 2 (vertices in Fig. 7.25 only)', True, ('7', '10', '11'),
                 _poly('PK_phi2', [
                     (0.0, 0.0), (q, 0.0), (q, b), (0.0, b),        # rotate and translate
                     (-q, b), (-q, 0.0), (0.0, 0.0),                # undo the rotation
                     (q, 0.0), (q, -b), (0.0, -b),
                     (-q, -b), (-q, 0.0)],
                       'rectilinear loops: rotate, translate, rotate back, translate back')),
        GaitSpec(sid, 'PK_phi3', 'figure-eight of two rectangles on either side of a1 = 0',
                 Claim('theta', 0, ('x', 'y'), 1e-6, 'zeta', 'kinematic',
                       text='rho = 0 throughout; rotates the board'),
                 'Table 7.8 row 3 (vertices in Fig. 7.25 only)', True, ('7', '11'),
                 _poly('PK_phi3', [(0.0, -b), (q, -b), (q, b), (0.0, b),
                                   (0.0, -b), (-q, -b), (-q, b), (0.0, b)],
                       'two rectangles sharing the edge a1 = 0, opposite senses')),
        GaitSpec(sid, 'PD_phi1', 'zero-area arc symmetric about a1 = 0, G1 > 0',
                 Claim('x', 0, ('y', 'theta'), 0.05, 'net', 'purely_dynamic',
                       text='only I_DYN along xi1; moves the board along x; rho <= 0'),
                 'Table 7.9 row 1, Fig. 7.27', False, ('7', '8'),
                 _expr('PD_phi1', ('pi/5*(1 - 2*sin(t)^2)', 'pi/3*sin(t)'),
                       'a1 = pi/5 cos 2t, a2 = pi/3 sin t')),
        GaitSpec(sid, 'PD_phi2', 'zero-area arc',
                 Claim('y', 0, (), 0.0, 'net', 'purely_dynamic',
                       text='moves the board along y (G2 = 0: only by non-commutativity)'),
                 'Table 7.9 row 2, Fig. 7.27', False, ('10',),
                 _expr('PD_phi2', ('5*pi/11*sin(t)', '5*pi/11*(1 - 2*sin(t)^2)'),
                       'a1 = 5pi/11 sin t, a2 = 5pi/11 cos 2t')),
        GaitSpec(sid, 'PD_phi3', 'zero-area arc shifted to a1 = pi/4',
                 Claim('theta', 0, (), 0.0, 'net', 'purely_dynamic',
                       text='rotates the board'),
                 'Table 7.9 row 3, Fig. 7.27', False, (),
                 _expr('PD_phi3', ('pi/5*(1 - 2*sin(t)^2) + pi/4', 'pi/3*sin(t)'),
                       'PD_phi1 shifted by pi/4 in a1')),
        GaitSpec(sid, 'KD_phi1', 'ellipse symmetric about a1 = 0',
                 Claim('x', 0, ('y', 'theta'), 0.05, 'net', 'kinodynamic',
                       text='I_GEO and I_DYN along xi1 with the same sign; moves along x'),
                 'Table 7.10 row 1, Fig. 7.28', False, (),
                 _expr('KD_phi1', ('pi/4*cos(t)', 'pi/2*sin(t)'), 'ellipse')),
        GaitSpec(sid, 'KD_phi2', 'Lissajous 2:3 curve',
                 Claim('y', 0, (), 0.0, 'net', 'kinodynamic',
                       text='I_GEO and I_DYN zero along xi2, y motion by non-commutativity'),
                 'Table 7.10 row 2, Figs. 7.28-7.29', False, ('10',),
                 _expr('KD_phi2', ('pi/4*sin(2*t)', 'pi/3*sin(3*t)'), 'Lissajous 2:3'),
                 expected='fails (class only): I_GEO vanishes in every direction by the '
                          'symmetries t -> -t and t -> pi - t of this curve (F1 even, F3 odd '
                          'in a1), so it is purely dynamic by Section 6.3; the y motion '
                          'holds'),
        GaitSpec(sid, 'KD_phi3', 'figure-eight across a1 = 0',
                 Claim('theta', 0, (), 0.0, 'net', 'kinodynamic',
                       text='rotates the board'),
                 'Table 7.10 row 3, Figs. 7.28-7.29', False, (),
                 _expr('KD_phi3', ('pi/4*sin(t)', 'pi/3*sin(2*t)'), 'figure-eight')),
    ]


def _vi_snakeboard() -> list[GaitSpec]:
    sid = 'vi_snakeboard'
    s2 = '/sqrt(2)'
    return [
        GaitSpec(sid, 'KD_phi1', 'ellipse', Claim(
            'x', 0, (), 0.0, 'net', 'kinodynamic',
            text='I_GEO and I_DYN along xi1 with the same sign; moves along x'),
                 'Table 7.14 row 1, Fig. 7.37', False, (),
                 _expr('KD_phi1', (f'-(pi/2*sin(t) + pi/4*cos(t)){s2}',
                                   f'(-pi/2*sin(t) + pi/4*cos(t)){s2}'), 'ellipse')),
        GaitSpec(sid, 'KD_phi2', 'figure-eight', Claim(
            'y', 0, (), 0.0, 'net', 'kinodynamic',
            text='I_GEO and I_DYN along xi2; moves along y'),
                 'Table 7.14 row 2, Fig. 7.37', False, (),
                 _expr('KD_phi2', (f'(pi/2*sin(2*t) + pi/4*sin(t)){s2}',
                                   f'-(pi/2*sin(2*t) - pi/4*sin(t)){s2}'), 'figure-eight')),
        GaitSpec(sid, 'KD_phi3', 'figure-eight with loops on either side of a1 = a2',
                 Claim('theta', 1, ('x', 'y'), 1e-6, 'zeta', 'kinodynamic',
                       text='I_GEO and I_DYN only along xi3; rotates the board (positive '
                       'theta, Ch. 8)'),
                 'Table 7.14 row 3 with erratum 19 (sign of alpha2 flipped), Fig. 7.37',
                 False, ('17', '19'),
                 _expr('KD_phi3', (f'(pi/3*sin(2*t) + pi/3*sin(t)){s2}',
                                   f'(pi/3*sin(2*t) - pi/3*sin(t)){s2}'), 'figure-eight')),
        GaitSpec(sid, 'KD_phi3_printed', 'Table 7.14 row 3 exactly as printed',
                 Claim('theta', 1, ('x', 'y'), 1e-6, 'zeta', 'kinodynamic',
                       text='rotates the board'),
                 'Table 7.14 row 3 as printed', False, ('19',),
                 _expr('KD_phi3_printed', (f'(pi/3*sin(2*t) + pi/3*sin(t)){s2}',
                                           f'(-pi/3*sin(2*t) + pi/3*sin(t)){s2}'),
                       'loops straddle a1 = -a2'),
                 expected='fails: erratum 19 (moves along y, does not rotate)'),
        *_vi_pk(), *_vi_pd(), *_ch8()]


def _vi_pk() -> list[GaitSpec]:
    sid = 'vi_snakeboard'
    r2 = math.sqrt(2.0)
    d, a = 0.6, 0.3
    diag = ((-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0), (1.0, 1.0))

    def kin(name: str, loops: tuple, description: str) -> KinematicGait:
        return KinematicGait(name=name, system_id=sid, loops=loops, description=description)

    def eight(h1: tuple, h2: tuple, s: float) -> tuple:
        return (((0.0, 0.0), h1, (s, s)), ((0.0, 0.0), h2, (s, s)))

    return [
        GaitSpec(sid, 'PK_phi1', 'closed rho = 0 integral curve about the origin (diamond)',
                 Claim('x', 0, ('y', 'theta'), 0.01, 'zeta', 'kinematic',
                       text='envelopes volume solely under F1; a small motion along x'),
                 'Table 7.12 row 1 (vertices in Fig. 7.34 only)', True, ('20',),
                 kin('PK_phi1', (((d, 0.0), diag, (d * r2, d * r2)),),
                     'four integral-curve legs through (+-0.6, 0), (0, +-0.6)')),
        GaitSpec(sid, 'PK_phi2', 'figure-eight of two rho = 0 loops mirrored across a1 = -a2',
                 Claim('y', 0, ('x', 'theta'), 1e-6, 'zeta', 'kinematic',
                       text='envelopes volume only under F2 (odd about a1 = -a2): y motion'),
                 'Table 7.12 row 2 (vertices in Fig. 7.34 only)', True, ('17', '20'),
                 kin('PK_phi2', eight(((1.0, -1.0), (1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0)),
                                      ((1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)),
                                      0.35 * r2),
                     'loops on either side of a1 = -a2, opposite senses')),
        GaitSpec(sid, 'PK_phi3', 'figure-eight of two rho = 0 loops mirrored across a1 = a2',
                 Claim('theta', 0, ('x', 'y'), 1e-6, 'zeta', 'kinematic',
                       text='envelopes volume only under F3 (odd about a1 = a2): rotates'),
                 'Table 7.12 row 3 (vertices in Fig. 7.34 only)', True, ('17', '20'),
                 kin('PK_phi3', eight(((1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)),
                                      ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)),
                                      a * r2),
                     'loops on either side of a1 = a2, opposite senses')),
    ]


def _vi_pd() -> list[GaitSpec]:
    sid = 'vi_snakeboard'
    note = ' (G1 is even about both symmetry lines, so x motion remains)'
    return [
        GaitSpec(sid, 'PD_phi1', 'retraced arc symmetric about a1 = a2 through the origin',
                 Claim('x', 0, ('y', 'theta'), 0.02, 'zeta', 'purely_dynamic',
                       text='zero area, G1 same-signed, centred at odd points of G2, G3: '
                       'I_DYN along xi1, moves along x'),
                 'Table 7.13 row 1 (table body missing)', True, ('17', '20'),
                 _expr('PD_phi1', ('0.8*sin(t) + 0.4*cos(2*t)', '0.8*sin(t) - 0.4*cos(2*t)'),
                       'a1 - a2 = 0.8 cos 2t, a1 + a2 = 1.6 sin t')),
        GaitSpec(sid, 'PD_phi2', 'segment across a1 = a2 centred at (0.6, 0.6)',
                 Claim('y', 0, ('theta',), 1e-6, 'zeta', 'purely_dynamic',
                       text='non-zero I_DYN along xi2: translates along y' + note),
                 'Table 7.13 row 2 (table body missing)', True, ('17', '20'),
                 _expr('PD_phi2', ('0.6 + sin(t)', '0.6 - sin(t)'),
                       'on one side of a1 = -a2 (G2 same-signed), symmetric about a1 = a2')),
        GaitSpec(sid, 'PD_phi3', 'segment across a1 = -a2 centred at (0.6, -0.6)',
                 Claim('theta', 0, ('y',), 1e-6, 'zeta', 'purely_dynamic',
                       text='non-zero I_DYN along xi3: rotates the board' + note),
                 'Table 7.13 row 3 (table body missing)', True, ('17', '20'),
                 _expr('PD_phi3', ('0.6 + sin(t)', '-0.6 + sin(t)'),
                       'on one side of a1 = a2 (G3 same-signed), symmetric about a1 = -a2')),
    ]


def _ch8() -> list[GaitSpec]:
    sid = 'vi_snakeboard'
    pset = 'ch8_robot'
    a = 0.3  # the rho = 0 cone of the Ch. 8 robot is narrower than the default's
    r2 = math.sqrt(2.0)
    return [
        GaitSpec(sid, 'ch8_PD_phi', 'Table 8.1 row 1 on the Ch. 8 robot (R = 2L)',
                 Claim('x', 0, (), 0.0, 'net', 'purely_dynamic',
                       text='purely dynamic gait that moves the robot along x'),
                 'Table 8.1 row 1, Fig. 8.3', False, ('22', '23'),
                 _expr('ch8_PD_phi', ('3*pi/4*sin(t)', 'sin(t)'), 'a1 = 3pi/4 sin t, '
                       'a2 = sin t'), parameter_set=pset),
        GaitSpec(sid, 'ch8_PK_phi2', 'the PK phi2 loops of the Ch. 8 robot (rho = 0 curves)',
                 Claim('y', 0, ('x', 'theta'), 1e-6, 'zeta', 'kinematic',
                       text='gait through the vertices of Fig. 7.34: moves the robot along y'),
                 'Table 8.1 row 2 (vertices in Fig. 7.34 only), Fig. 8.5', True,
                 ('20', '22', '23'),
                 KinematicGait(name='ch8_PK_phi2', system_id=sid, parameter_set=pset,
                               loops=(((0.0, 0.0), ((1.0, -1.0), (1.0, 1.0), (-1.0, 1.0),
                                                    (-1.0, -1.0)), (a * r2, a * r2)),
                                      ((0.0, 0.0), ((1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0),
                                                    (1.0, 1.0)), (a * r2, a * r2))),
                               description='exact rho = 0 loops instead of the thesis\' '
                               'straight-line polygon'),
                 parameter_set=pset),
        GaitSpec(sid, 'ch8_KD_phi3', 'KD phi3 (erratum 19) on the Ch. 8 robot',
                 Claim('theta', 1, ('x', 'y'), 1e-6, 'zeta', 'kinodynamic',
                       text='rotates the robot towards positive theta'),
                 'Table 8.1 row 3 = Table 7.14 row 3, Fig. 8.7', False, ('19', '22', '23'),
                 _expr('ch8_KD_phi3', ('(pi/3*sin(2*t) + pi/3*sin(t))/sqrt(2)',
                                       '(pi/3*sin(2*t) - pi/3*sin(t))/sqrt(2)'),
                       'figure-eight'), parameter_set=pset),
        GaitSpec(sid, 'essboard', 'casters in phase and almost parallel: thin loop about '
                 'a1 = a2', Claim('x', 1, ('y', 'theta'), 1e-6, 'zeta', 'kinodynamic',
                                  text='Essboard-like gait: drives the board forward'),
                 'Fig. 8.10 (no formula given)', True, ('24',),
                 _expr('essboard', ('pi/4*sin(t)', 'pi/4*sin(t + 0.3)'),
                       'a2 leads a1 by 0.3 rad'), parameter_set=pset),
    ]


def _four_link_snake() -> list[GaitSpec]:
    sid = 'four_link_snake'
    return [
        GaitSpec(sid, 'phi1', 'non-intersecting loop in the positive regions of all three '
                 'height functions', Claim('theta', 0, ('x', 'y'), 0.0, 'net', 'kinematic',
                                           text='rotates the snake every cycle'),
                 'Table 9.1 row 1 (empty in the dissertation)', True, ('1', '11'),
                 _expr('phi1', ('pi/2 + pi/6*cos(t)', '-pi/2 + pi/6*sin(t)', 'pi/2'),
                       'circle about (pi/2, -pi/2, pi/2)')),
        GaitSpec(sid, 'phi2', 'figure-eight through the origin (zero set of all F)',
                 Claim('theta', 0, ('x', 'y'), 0.0, 'net', 'kinematic',
                       text='self-intersecting at the zero level set, loops of opposite '
                       'sense in regions of opposite sign: rotates the snake'),
                 'Table 9.1 row 2 (empty in the dissertation)', True, ('1', '11'),
                 _expr('phi2', ('pi/3*sin(t)', '-pi/3*sin(t)', 'pi/4*sin(2*t)'),
                       'figure-eight through the origin')),
    ]


_MIXED = {
    'snakeboard': _snakeboard,
    'vi_snakeboard': _vi_snakeboard,
    'four_link_snake': _four_link_snake,
}


def mixed_library(system_id: str) -> list[GaitSpec]:
    """Return the library gaits of a mixed system or of the four-link snake."""
    if system_id not in _MIXED:
        raise GaitError(f'no mixed-system library for {system_id!r}.')
    return _MIXED[system_id]()
