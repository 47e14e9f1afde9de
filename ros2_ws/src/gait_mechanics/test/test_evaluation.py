"""Tests of gait evaluation: I_GEO by line and by area, rho, I_DYN, gait classes."""

from __future__ import annotations

from collections.abc import Callable
import math
from typing import Any

import numpy as np
import pytest
from scipy.integrate import quad

from gait_mechanics.catalog import SYSTEM_IDS
from gait_mechanics.evaluation import (
    evaluate_gait, geometric_phase_area, geometric_phase_line, momentum_along,
)
from gait_mechanics.gaits import ExpressionGait, library_gaits, PolygonGait

TOL = 1e-8
LIBRARY = [(sid, spec.name) for sid in SYSTEM_IDS for spec in library_gaits(sid)]


def _model(model_of: Callable[..., Any], sid: str, name: str | None = None) -> Any:
    pset = None
    if name is not None:
        pset = next(s for s in library_gaits(sid) if s.name == name).parameter_set
    return model_of(sid, None, pset)


@pytest.mark.parametrize(('sid', 'name'), LIBRARY)
def test_line_and_area_integrals_agree_on_library_gaits(model_of: Callable[..., Any],
                                                        sid: str, name: str) -> None:
    spec = next(s for s in library_gaits(sid) if s.name == name)
    model = _model(model_of, sid, name)
    line = geometric_phase_line(model, spec.gait)
    area = geometric_phase_area(model, spec.gait)
    assert np.max(np.abs(line - area)) < TOL * (1.0 + np.max(np.abs(line)))


CURVES = {
    'circle_ccw': ('-pi/2 + 0.8*cos(t)', 'pi/2 + 0.8*sin(t)'),
    'circle_cw': ('-pi/2 + 0.8*cos(t)', 'pi/2 - 0.8*sin(t)'),
    'circle_twice': ('-pi/2 + 0.6*cos(2*t)', 'pi/2 + 0.6*sin(2*t)'),
    'figure_eight': ('1.2*sin(t)', '0.9*sin(2*t)'),
    'limacon_loop': ('0.3 + (0.5 + cos(t))*cos(t)', '0.2 + (0.5 + cos(t))*sin(t)'),
}


@pytest.mark.parametrize('name', sorted(CURVES))
def test_line_and_area_agree_on_test_curves(model_of: Callable[..., Any], name: str) -> None:
    model = model_of('floating_snake')
    gait = ExpressionGait(name=name, expressions=CURVES[name])
    line = geometric_phase_line(model, gait)
    area = geometric_phase_area(model, gait)
    assert np.max(np.abs(line - area)) < TOL
    assert abs(line[2]) > 1e-3


def test_line_and_area_agree_on_a_polygon(model_of: Callable[..., Any]) -> None:
    model = model_of('kinematic_snake')
    gait = PolygonGait(vertices=((1.0, 1.2), (2.0, 1.4), (2.2, 2.3), (1.5, 2.0), (1.1, 2.4)))
    line = geometric_phase_line(model, gait)
    area = geometric_phase_area(model, gait)
    assert np.max(np.abs(line - area)) < TOL * (1 + np.max(np.abs(line)))


def test_orientation_and_winding_sign(model_of: Callable[..., Any]) -> None:
    """Reversing a loop flips I_GEO; a loop run twice doubles it (winding number 2)."""
    model = model_of('floating_snake')
    ccw = geometric_phase_area(model, ExpressionGait(expressions=CURVES['circle_ccw']))
    cw = geometric_phase_area(model, ExpressionGait(expressions=CURVES['circle_cw']))
    np.testing.assert_allclose(ccw, -cw, atol=1e-12)
    once = ExpressionGait(expressions=('-pi/2 + 0.6*cos(t)', 'pi/2 + 0.6*sin(t)'))
    twice = ExpressionGait(expressions=CURVES['circle_twice'])
    np.testing.assert_allclose(geometric_phase_area(model, twice),
                               2 * geometric_phase_area(model, once), atol=1e-12)


def test_small_circle_gives_minus_pi_eps2_F(model_of: Callable[..., Any]) -> None:
    """Errata item 1: for a small ccw loop, I_GEO = -(area) F(centre) (eq. 6.2 with 6.6)."""
    model = model_of('floating_snake')
    eps, c = 1e-2, (-0.7, 0.4)
    gait = ExpressionGait(expressions=(f'{c[0]} + {eps}*cos(t)', f'{c[1]} + {eps}*sin(t)'))
    line = geometric_phase_line(model, gait)
    a1, a2 = c
    F3 = 24 * (math.sin(a1) - math.sin(a2)) / (
        19 + 6 * math.cos(a1) + 2 * math.cos(a1 - a2) + 6 * math.cos(a2)) ** 2
    assert abs(line[2] - (-math.pi * eps ** 2 * F3)) < 1e-4 * abs(line[2])


class _PrintedF3:
    """The floating snake's height function exactly as printed in 7.1.1 (errata 2)."""

    l = 3  # noqa: E741

    def height(self, r: np.ndarray) -> np.ndarray:
        a1, a2 = np.asarray(r)
        f3 = 24 * (np.sin(a1) - np.sin(a2)) / (
            19 + 6 * np.cos(a1) + 2 * np.cos(a1 - a2) + 6 * np.cos(a2)) ** 2
        return np.stack([np.zeros_like(f3), np.zeros_like(f3), f3])


@pytest.mark.parametrize('name', ['phi1', 'phi2', 'square'])
def test_area_of_printed_height_function_equals_line_integral(model_of: Callable[..., Any],
                                                              name: str) -> None:
    model = model_of('floating_snake')
    spec = next(s for s in library_gaits('floating_snake') if s.name == name)
    line = geometric_phase_line(model, spec.gait)
    area = geometric_phase_area(_PrintedF3(), spec.gait)
    assert abs(line[2] - area[2]) < TOL
    assert line[2] < 0  # Table 7.2 / Fig. 7.5: clockwise rotation


def test_snakeboard_rho_matches_erratum_7_closed_form(model_of: Callable[..., Any]) -> None:
    """rho_dot = +J_r cos(a1) a1_dot a2_dot up to the constant normalisation of rho."""
    model = model_of('snakeboard')
    spec = next(s for s in library_gaits('snakeboard') if s.name == 'PD_phi1')
    gait = spec.gait
    t = np.linspace(0.0, 2 * math.pi, 13)[1:]
    rho = momentum_along(model, gait, t)[0]
    jr = model.parameters['J_r']

    def rate(s: float) -> float:
        r, rd = gait.r(s), gait.r_dot(s)
        return jr * math.cos(r[0]) * rd[0] * rd[1]

    closed = np.array([quad(rate, 0.0, ti, epsabs=1e-13, epsrel=1e-13, limit=200)[0]
                       for ti in t])
    big = np.abs(closed) > 1e-3
    ratio = rho[big] / closed[big]
    assert np.ptp(ratio) < 1e-8 * abs(ratio[0])
    # The thesis (Fig. 7.27) notes rho <= 0 throughout PD phi1, which fixes the sign of
    # the normalisation it uses; erratum 7 says the printed (7.20) has the wrong sign.
    dense = momentum_along(model, gait, np.linspace(0.0, 2 * math.pi, 201)[1:])[0]
    assert np.all(np.sign(ratio[0]) * dense <= 1e-12) or np.all(np.sign(ratio[0]) * dense
                                                                >= -1e-12)


@pytest.mark.parametrize(('sid', 'name', 'kind'), [
    ('trikke', 'phi1', 'purely_dynamic'),
    ('snakeboard', 'PK_phi1', 'kinematic'),
    ('snakeboard', 'PD_phi1', 'purely_dynamic'),
    ('snakeboard', 'KD_phi1', 'kinodynamic'),
    ('floating_snake', 'phi1', 'kinematic'),
])
def test_gait_classes(model_of: Callable[..., Any], sid: str, name: str, kind: str) -> None:
    spec = next(s for s in library_gaits(sid) if s.name == name)
    ev = evaluate_gait(model_of(sid), spec.gait)
    assert ev.gait_type == kind
    np.testing.assert_allclose(ev.zeta, ev.I_geo + ev.I_dyn, atol=1e-15)
