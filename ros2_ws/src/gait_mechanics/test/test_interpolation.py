"""
gait_mechanics.interpolation against closed forms.

A cubic (quintic) through its own end states is reproduced exactly, the boundary conditions
hold, and the cubic is scipy's CubicHermiteSpline (and the quintic scipy's
BPoly.from_derivatives) on one interval.
"""

from __future__ import annotations

from gait_mechanics.interpolation import cubic_hermite, quintic
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from scipy.interpolate import BPoly, CubicHermiteSpline

c = st.floats(-3.0, 3.0, allow_nan=False)
duration = st.floats(0.05, 4.0, allow_nan=False)
frac = st.floats(0.0, 1.0)


def poly(coef: tuple[float, ...], t: float, order: int) -> float:
    """Value of sum coef[k] t^k or of its first/second derivative."""
    return float(np.polyval(np.polyder(np.array(coef[::-1]), order) if order else
                            np.array(coef[::-1]), t))


@given(st.tuples(c, c, c, c), duration, frac)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_hermite_reproduces_a_cubic(coef: tuple[float, ...], T: float, u: float) -> None:
    ends = [(poly(coef, t, 0), poly(coef, t, 1)) for t in (0.0, T)]
    t = u * T
    p, v, a = cubic_hermite(ends[0][0], ends[0][1], ends[1][0], ends[1][1], T, t)
    scale = 1.0 + max(abs(x) for x in coef) * (1 + T) ** 3
    for got, order in ((p, 0), (v, 1), (a, 2)):
        assert got == pytest.approx(poly(coef, t, order), abs=1e-9 * scale)


@given(c, c, c, c, duration, frac)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_hermite_is_scipys_cubic_hermite_spline(p0: float, v0: float, p1: float, v1: float,
                                                T: float, u: float) -> None:
    spline = CubicHermiteSpline([0.0, T], [p0, p1], [v0, v1])
    p, v, a = cubic_hermite(p0, v0, p1, v1, T, u * T)
    scale = 1.0 + (abs(p0) + abs(p1)) / T ** 2 + (abs(v0) + abs(v1)) / T
    assert p == pytest.approx(float(spline(u * T)), abs=1e-9 * scale)
    assert v == pytest.approx(float(spline(u * T, 1)), abs=1e-9 * scale)
    assert a == pytest.approx(float(spline(u * T, 2)), abs=1e-8 * scale)


@given(st.tuples(c, c, c, c, c, c), duration, frac)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_quintic_reproduces_a_quintic(coef: tuple[float, ...], T: float, u: float) -> None:
    ends = [tuple(poly(coef, t, k) for k in range(3)) for t in (0.0, T)]
    t = u * T
    got = quintic(*ends[0], *ends[1], T, t)
    scale = 1.0 + max(abs(x) for x in coef) * (1 + T) ** 5 / min(T, 1.0) ** 2
    for value, order in zip(got, range(3), strict=True):
        assert value == pytest.approx(poly(coef, t, order), abs=1e-9 * scale)


@given(c, c, c, c, c, c, duration)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_quintic_meets_its_boundary_conditions(p0, v0, a0, p1, v1, a1, T) -> None:
    scale = 1.0 + (abs(p0) + abs(p1)) / T ** 2 + (abs(v0) + abs(v1)) / T + abs(a0) + abs(a1)
    for t, want in ((0.0, (p0, v0, a0)), (T, (p1, v1, a1))):
        got = quintic(p0, v0, a0, p1, v1, a1, T, t)
        assert got == pytest.approx(want, abs=1e-9 * scale)
    # the same curve as scipy's Bernstein polynomial from the derivatives
    bp = BPoly.from_derivatives([0.0, T], [[p0, v0, a0], [p1, v1, a1]])
    for t in np.linspace(0.0, T, 5):
        got = quintic(p0, v0, a0, p1, v1, a1, T, t)
        want = (float(bp(t)), float(bp(t, 1)), float(bp(t, 2)))
        assert got == pytest.approx(want, abs=1e-8 * scale)


def test_broadcasting_many_joints_at_many_times() -> None:
    p0, v0 = np.array([0.0, 1.0, -2.0]), np.array([1.0, 0.0, 0.5])
    p1, v1 = np.array([2.0, -1.0, 0.0]), np.array([0.0, 0.3, -0.5])
    t = np.linspace(0.0, 1.5, 7)
    p, v, a = cubic_hermite(p0[:, None], v0[:, None], p1[:, None], v1[:, None], 1.5, t[None, :])
    assert p.shape == v.shape == a.shape == (3, 7)
    for j in range(3):
        spline = CubicHermiteSpline([0.0, 1.5], [p0[j], p1[j]], [v0[j], v1[j]])
        assert p[j] == pytest.approx(spline(t)) and v[j] == pytest.approx(spline(t, 1))
    q, dq, ddq = quintic(p0[:, None], 0.0, 0.0, p1[:, None], v1[:, None], 0.0, 1.5, t[None, :])
    assert q.shape == dq.shape == ddq.shape == (3, 7)
    assert q[:, 0] == pytest.approx(p0) and dq[:, -1] == pytest.approx(v1)
