"""
Polynomial interpolation of one segment from its end states (numpy only, no sympy).

The one implementation of each blend the suite uses:

- :func:`cubic_hermite`: the cubic with given positions and velocities at both ends (the
  executor's sampler between knots with velocities, the digital twin's command signal, the
  analysis between odometry samples);
- :func:`quintic`: the quintic with given positions, velocities and accelerations at both
  ends (the sampler between knots with accelerations, the planner's approach and departure).

Both take the segment duration ``T`` and the time ``t`` from the segment start (not clipped:
outside ``[0, T]`` the polynomial extends) and return ``(position, velocity, acceleration)``
at ``t``. Arguments broadcast with numpy's rules, so one call evaluates many joints at one
time (``p0`` of shape (n,), ``t`` a float) or at many times (``p0[:, None]``,
``t[None, :]``).

The cubic is the piecewise cubic Hermite interpolant of :class:`scipy.interpolate.
CubicHermiteSpline` on one interval (the tests check the two against each other). It is
written out instead of built with scipy because the executor evaluates one segment per
control tick: constructing a ``CubicHermiteSpline`` and evaluating it and its two derivatives
costs about ten times as much as the polynomial below (8 joints: 150 versus 17 us of CPU).
"""

from __future__ import annotations

import numpy as np

__all__ = ['cubic_hermite', 'quintic']

ArrayLike = float | np.ndarray


def cubic_hermite(p0: ArrayLike, v0: ArrayLike, p1: ArrayLike, v1: ArrayLike, T: float,
                  t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Evaluate the cubic with ``p(0) = p0, p'(0) = v0, p(T) = p1, p'(T) = v1`` at ``t``.

    ``p(t) = p0 + v0 t + c2 t^2 + c3 t^3`` with ``c2 = (3 d - (2 v0 + v1) T) / T^2`` and
    ``c3 = (-2 d + (v0 + v1) T) / T^3``, ``d = p1 - p0`` (the Hermite basis
    ``h00 p0 + h10 T v0 + h01 p1 + h11 T v1`` in power form).

    :param T: segment duration, > 0.
    :param t: time from the segment start.
    :returns: position, velocity and acceleration at ``t`` (broadcast shape).
    """
    d = p1 - p0
    c2 = (3.0 * d - (2.0 * v0 + v1) * T) / (T * T)
    c3 = (-2.0 * d + (v0 + v1) * T) / (T * T * T)
    return (p0 + t * (v0 + t * (c2 + t * c3)), v0 + t * (2.0 * c2 + 3.0 * c3 * t),
            2.0 * c2 + 6.0 * c3 * t)


def quintic(p0: ArrayLike, v0: ArrayLike, a0: ArrayLike, p1: ArrayLike, v1: ArrayLike,
            a1: ArrayLike, T: float,
            t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Evaluate the quintic with position, velocity and acceleration given at ``t = 0`` and ``T``.

    ``p(t) = p0 + v0 t + a0 t^2 / 2 + c3 t^3 + c4 t^4 + c5 t^5``, the three top coefficients
    solving ``p(T) = p1, p'(T) = v1, p''(T) = a1`` (``d = p1 - p0``)::

        c3 = (20 d - (8 v1 + 12 v0) T - (3 a0 - a1) T^2) / (2 T^3)
        c4 = (-30 d + (14 v1 + 16 v0) T + (3 a0 - 2 a1) T^2) / (2 T^4)
        c5 = (12 d - 6 (v1 + v0) T + (a1 - a0) T^2) / (2 T^5)

    :param T: segment duration, > 0.
    :param t: time from the segment start.
    :returns: position, velocity and acceleration at ``t`` (broadcast shape).
    """
    d = p1 - p0
    T2 = T * T
    c2 = 0.5 * a0
    c3 = (20.0 * d - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T2) / (2.0 * T2 * T)
    c4 = (-30.0 * d + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T2) / \
        (2.0 * T2 * T2)
    c5 = (12.0 * d - 6.0 * (v1 + v0) * T + (a1 - a0) * T2) / (2.0 * T2 * T2 * T)
    pos = p0 + t * (v0 + t * (c2 + t * (c3 + t * (c4 + t * c5))))
    vel = v0 + t * (2.0 * c2 + t * (3.0 * c3 + t * (4.0 * c4 + t * 5.0 * c5)))
    acc = 2.0 * c2 + t * (6.0 * c3 + t * (12.0 * c4 + t * 20.0 * c5))
    return pos, vel, acc
