"""
Closed polygons and piecewise curves in the base space (the square gaits).

A polygon is traversed vertex to vertex; on each edge the time law is either ``'smooth'``
(u - sin(2 pi u)/(2 pi): velocity and acceleration vanish at every vertex, so a robot can
follow the corners) or ``'linear'`` (constant speed, velocity jumps at the vertices). Edge
durations are proportional to the edge lengths (``timing='length'``) or equal
(``timing='equal'``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
import math

import numpy as np

from gait_mechanics.errors import GaitError
from gait_mechanics.gaits.base import Gait, TWO_PI

__all__ = ['PiecewiseGait', 'PolygonGait', 'smooth_step']


def smooth_step(u: np.ndarray, order: int) -> np.ndarray:
    """
    Return the smooth edge time law sigma(u) = u - sin(2 pi u)/(2 pi) or its derivatives.

    sigma(0) = 0, sigma(1) = 1, and sigma' and sigma'' vanish at both ends.

    :param u: edge-local time in [0, 1].
    :param order: 0, 1 or 2.
    :returns: sigma^(order)(u).
    """
    u = np.asarray(u, dtype=float)
    w = 2.0 * math.pi
    if order == 0:
        return u - np.sin(w * u) / w
    if order == 1:
        return 1.0 - np.cos(w * u)
    return w * np.sin(w * u)


def _time_law(u: np.ndarray, order: int, law: str) -> np.ndarray:
    if law == 'smooth':
        return smooth_step(u, order)
    u = np.asarray(u, dtype=float)
    return (u, np.ones_like(u), np.zeros_like(u))[order]


@dataclass(frozen=True, kw_only=True)
class PolygonGait(Gait):
    """
    A closed polygon through ``vertices`` (the last vertex joins the first).

    :param vertices: the corners, each a tuple of m base values.
    :param time_law: ``'smooth'`` or ``'linear'`` (see the module docstring).
    :param timing: ``'length'`` or ``'equal'``.
    """

    vertices: tuple[tuple[float, ...], ...] = ()
    time_law: str = 'smooth'
    timing: str = 'length'

    def __post_init__(self) -> None:
        """Validate the vertices and the time law."""
        if len(self.vertices) < 2:
            raise GaitError(f'a polygon needs at least 2 vertices, got {len(self.vertices)}.')
        dims = {len(v) for v in self.vertices}
        if len(dims) != 1:
            raise GaitError(f'all vertices must have the same dimension, got {sorted(dims)}.')
        if not np.all(np.isfinite(np.asarray(self.vertices, dtype=float))):
            raise GaitError(f'vertices must be finite, got {self.vertices!r}.')
        if self.time_law not in ('smooth', 'linear'):
            raise GaitError(f"time_law must be 'smooth' or 'linear', got {self.time_law!r}.")
        if self.timing not in ('length', 'equal'):
            raise GaitError(f"timing must be 'length' or 'equal', got {self.timing!r}.")
        if float(np.sum(self._lengths)) == 0.0:
            raise GaitError('a polygon needs at least two distinct vertices.')
        super().__post_init__()

    @property
    def base_dim(self) -> int:
        """Return the number of base variables m."""
        return len(self.vertices[0])

    @cached_property
    def _points(self) -> np.ndarray:
        v = np.asarray(self.vertices, dtype=float)
        return np.vstack([v, v[:1]])

    @cached_property
    def _lengths(self) -> np.ndarray:
        return np.linalg.norm(np.diff(self._points, axis=0), axis=1)

    @cached_property
    def _knots(self) -> np.ndarray:
        """Phases of the vertices, 0 = first vertex, 2*pi = back to it."""
        n = len(self._lengths)
        weights = self._lengths if self.timing == 'length' else np.ones(n)
        weights = np.where(self._lengths > 0, weights, 0.0)
        return TWO_PI * np.concatenate([[0.0], np.cumsum(weights)]) / np.sum(weights)

    def _raw(self, s: np.ndarray, order: int) -> np.ndarray:
        s = np.mod(np.asarray(s, dtype=float).reshape(-1), TWO_PI)
        knots = self._knots
        k = np.clip(np.searchsorted(knots, s, side='right') - 1, 0, len(knots) - 2)
        dur = knots[k + 1] - knots[k]
        safe = np.where(dur > 0, dur, 1.0)
        u = np.where(dur > 0, (s - knots[k]) / safe, 0.0)
        edge = (self._points[k + 1] - self._points[k]).T
        sig = _time_law(u, order, self.time_law)
        if order == 0:
            return self._points[k].T + edge * sig
        return edge * sig / safe ** order

    def _raw_breaks(self) -> tuple[float, ...]:
        return tuple(float(b) for b in self._knots[:-1])


@dataclass(frozen=True, kw_only=True)
class PiecewiseGait(Gait):
    """
    A closed curve made of consecutive pieces, each a gait traversed once.

    Piece k runs its own full cycle (phase 0 to 2*pi) during the fraction
    ``durations[k] / sum(durations)`` of the cycle. Consecutive pieces must join: the end of
    each piece is the start of the next, and the last ends where the first starts.

    :param pieces: the pieces (any gait representations; each may be open).
    :param durations: relative durations (default equal).
    """

    pieces: tuple[Gait, ...] = ()
    durations: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        """Check that the pieces join into a closed curve."""
        if not self.pieces:
            raise GaitError('a piecewise gait needs at least one piece.')
        dims = {p.base_dim for p in self.pieces}
        if len(dims) != 1:
            raise GaitError(f'all pieces must have the same dimension, got {sorted(dims)}.')
        if self.durations and len(self.durations) != len(self.pieces):
            raise GaitError(f'durations must have {len(self.pieces)} entries, '
                            f'got {len(self.durations)}.')
        if self.durations and not all(math.isfinite(d) and d > 0 for d in self.durations):
            raise GaitError(f'durations must be positive, got {self.durations!r}.')
        n = len(self.pieces)
        for k, piece in enumerate(self.pieces):
            end = piece._raw_unwrapped(np.array([TWO_PI]))[:, 0]
            nxt = self.pieces[(k + 1) % n]._raw_unwrapped(np.array([0.0]))[:, 0]
            gap = float(np.linalg.norm(end - nxt))
            if k < n - 1 and gap > 1e-9:
                raise GaitError(f'piece {k} of {self.name!r} ends at {end.tolist()} but piece '
                                f'{k + 1} starts at {nxt.tolist()} (gap {gap:.3g}).')
        super().__post_init__()

    @property
    def base_dim(self) -> int:
        """Return the number of base variables m."""
        return self.pieces[0].base_dim

    @cached_property
    def _knots(self) -> np.ndarray:
        w = np.asarray(self.durations or [1.0] * len(self.pieces), dtype=float)
        return TWO_PI * np.concatenate([[0.0], np.cumsum(w)]) / np.sum(w)

    def closure_gap(self) -> float:
        """Return the distance from the end of the last piece to the start of the first."""
        end = self.pieces[-1]._raw_unwrapped(np.array([TWO_PI]))[:, 0]
        start = self.pieces[0]._raw_unwrapped(np.array([0.0]))[:, 0]
        return float(np.linalg.norm(end - start))

    def _raw(self, s: np.ndarray, order: int) -> np.ndarray:
        s = np.mod(np.asarray(s, dtype=float).reshape(-1), TWO_PI)
        knots = self._knots
        idx = np.clip(np.searchsorted(knots, s, side='right') - 1, 0, len(self.pieces) - 1)
        out = np.empty((self.base_dim, s.size))
        for k, piece in enumerate(self.pieces):
            sel = idx == k
            if not np.any(sel):
                continue
            dur = knots[k + 1] - knots[k]
            local = TWO_PI * (s[sel] - knots[k]) / dur
            rate = TWO_PI / dur
            # The piece is evaluated with its own transformation (scale, offset, phase=0).
            t_local = local / piece.omega
            raw = piece._eval(t_local, order) / piece.omega ** order
            out[:, sel] = raw * rate ** order
        return out

    def _raw_breaks(self) -> tuple[float, ...]:
        breaks: list[float] = []
        for k, piece in enumerate(self.pieces):
            dur = self._knots[k + 1] - self._knots[k]
            for b in piece.breakpoints(1)[:-1]:
                breaks.append(float(self._knots[k] + dur * b / float(piece.period)))
        return tuple(sorted(set(breaks)))
