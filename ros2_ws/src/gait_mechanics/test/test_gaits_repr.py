"""Tests of the gait representations (expression, Fourier, polygon, piecewise)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gait_mechanics.errors import GaitError
from gait_mechanics.gaits import (
    expression_gait, ExpressionGait, FourierGait, PiecewiseGait, PolygonGait, smooth_step,
)
import itertools

TWO_PI = 2.0 * math.pi


def _fd_check(gait: object, t: np.ndarray, h: float = 1e-6) -> None:
    """r_dot and r_ddot are the derivatives of r (central differences, away from kinks)."""
    r_p, r_m = gait.r(t + h), gait.r(t - h)  # type: ignore[attr-defined]
    np.testing.assert_allclose(gait.r_dot(t), (r_p - r_m) / (2 * h), atol=2e-7)  # type: ignore
    d_p, d_m = gait.r_dot(t + h), gait.r_dot(t - h)  # type: ignore[attr-defined]
    np.testing.assert_allclose(gait.r_ddot(t), (d_p - d_m) / (2 * h), atol=2e-6)  # type: ignore


def test_expression_gait_values_and_derivatives() -> None:
    g = ExpressionGait(expressions=('pi/2*(sin(t) + sin(2*t))', 'cos(t)'))
    t = np.linspace(0.1, 6.0, 17)
    np.testing.assert_allclose(g.r(t)[0], np.pi / 2 * (np.sin(t) + np.sin(2 * t)), atol=1e-14)
    _fd_check(g, t)
    r, rd, rdd = g.state(1.3)
    np.testing.assert_allclose(r, g.r(1.3), atol=1e-15)
    np.testing.assert_allclose(rd, g.r_dot(1.3), atol=1e-14)
    np.testing.assert_allclose(rdd, g.r_ddot(1.3), atol=1e-14)


def test_period_phase_scale_offset() -> None:
    base = ExpressionGait(expressions=('1 + sin(t)', 'cos(t)'))
    g = base.with_(period=2.0, phase=0.5, scale=3.0, offset=(0.1, -0.2))
    t = np.linspace(0.0, 4.0, 9)
    s = np.pi * t + 0.5
    np.testing.assert_allclose(g.r(t)[0], 1 + 3 * np.sin(s) + 0.1, atol=1e-12)
    np.testing.assert_allclose(g.r(t)[1], 3 * np.cos(s) - 0.2, atol=1e-12)
    np.testing.assert_allclose(g.r_dot(t)[0], 3 * np.pi * np.cos(s), atol=1e-12)
    np.testing.assert_allclose(g.r_ddot(t)[1], -3 * np.pi ** 2 * np.cos(s), atol=1e-11)
    for bad in (0.0, 1e-300, 601.0, float('nan')):
        with pytest.raises(GaitError, match=r'period must be in \[0.01, 600\] seconds'):
            base.with_(period=bad)
    with pytest.raises(GaitError, match='offset must have 2 entries'):
        base.with_(offset=(1.0,))


def test_fourier_gait_matches_closed_form() -> None:
    g = FourierGait(a0=(0.5, 0.0), a=((1.0, 0.0), (0.0, 0.3)), b=((0.0, 0.2), (1.0,)))
    t = np.linspace(0.1, 6.0, 11)
    np.testing.assert_allclose(g.r(t)[0], 0.5 + np.cos(t) + 0.2 * np.sin(2 * t), atol=1e-14)
    np.testing.assert_allclose(g.r(t)[1], 0.3 * np.cos(2 * t) + np.sin(t), atol=1e-14)
    _fd_check(g, t)
    assert g.closure_gap() < 1e-14


def test_polygon_visits_vertices_with_zero_corner_velocity() -> None:
    verts = ((0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (0.0, 2.0))
    g = PolygonGait(vertices=verts)
    knots = g.breakpoints(1)
    assert knots.size == 5
    np.testing.assert_allclose(g.r(knots[:-1]).T, verts, atol=1e-14)
    np.testing.assert_allclose(g.r_dot(knots), 0.0, atol=1e-14)
    np.testing.assert_allclose(g.r_ddot(knots), 0.0, atol=1e-12)
    # durations proportional to edge lengths (1, 2, 1, 2)
    np.testing.assert_allclose(np.diff(knots) / TWO_PI, [1 / 6, 2 / 6, 1 / 6, 2 / 6])
    inner = np.concatenate([np.linspace(a + 0.05, b - 0.05, 5)
                            for a, b in itertools.pairwise(knots)])
    _fd_check(g, inner)
    assert abs(smooth_step(np.array(1.0), 0) - 1.0) < 1e-15


def test_piecewise_gait_joins_pieces() -> None:
    up = ExpressionGait(expressions=('t/(2*pi)', '0'))
    back = ExpressionGait(expressions=('1 - t/(2*pi)', 'sin(t/2)'))
    g = PiecewiseGait(pieces=(up, back), durations=(1.0, 3.0))
    np.testing.assert_allclose(g.r(np.array([0.0, TWO_PI / 4])).T, [[0, 0], [1, 0]],
                               atol=1e-14)
    assert g.closure_gap() < 1e-12
    t = np.array([0.5, 1.0, 3.0, 5.0])
    _fd_check(g, t)
    with pytest.raises(GaitError, match=r'piece 0 .* ends at'):
        PiecewiseGait(pieces=(up, ExpressionGait(expressions=('2', '0'))))


def test_open_curve_reports_the_gap() -> None:
    g = ExpressionGait(name='open', expressions=('t', 'cos(t)'))
    assert abs(g.closure_gap() - TWO_PI) < 1e-12
    with pytest.raises(GaitError, match=r"'open' does not close.*gap 6\.28"):
        g.check_closed()
    with pytest.raises(GaitError, match='gap'):
        expression_gait('floating_snake', ['t', 'cos(t)'])


def test_expression_gait_for_a_system() -> None:
    g = expression_gait('pivoting_snake', ['L*sin(t)', 'pi + R*cos(t)'], params={'L': 0.5})
    np.testing.assert_allclose(g.r(1.0), [0.5 * np.sin(1.0), np.pi + np.cos(1.0)], atol=1e-14)
    with pytest.raises(GaitError, match=r'2 base variables \(alpha1, alpha2\); got 3'):
        expression_gait('pivoting_snake', ['sin(t)', 'cos(t)', 't'])
    with pytest.raises(GaitError, match='unknown parameter'):
        expression_gait('pivoting_snake', ['sin(t)', 'cos(t)'], params={'nope': 1.0})


def test_reversed_gait_runs_backwards() -> None:
    g = ExpressionGait(expressions=('sin(t)', 'cos(2*t)'))
    rev = g.reversed()
    t = np.linspace(0.0, TWO_PI, 9)
    np.testing.assert_allclose(rev.r(t), g.r(TWO_PI - t), atol=1e-14)
    np.testing.assert_allclose(rev.r_dot(t), -g.r_dot(TWO_PI - t), atol=1e-13)
