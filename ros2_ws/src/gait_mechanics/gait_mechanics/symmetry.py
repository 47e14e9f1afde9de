"""
The symmetry rules of Section 6.2.1 that predict which components of I_GEO vanish.

For a reflection sigma of the base plane (about a line through the gait's centre: the
diagonals a2 - c2 = +-(a1 - c1) or the axes a1 = c1, a2 = c2), two facts decide:

- the gait: sigma maps the curve onto itself either keeping its sense of traversal
  (``'same'``, e.g. a figure-eight whose lobes swap; then the winding number is odd,
  w(sigma p) = -w(p)) or reversing it (``'reversed'``, e.g. an ellipse symmetric about its
  axis; then w(sigma p) = w(p));
- the height function: F_i(sigma p) = +F_i(p) (even) or -F_i(p) (odd) near the gait.

Since iint w F is invariant under the area-preserving change of variables p -> sigma p,
I_GEO^i = 0 whenever (same, even) or (reversed, odd): the rules "a loop symmetric about an
odd line encloses zero volume" and "a figure-eight symmetric about an even line encloses zero
volume". :func:`predict_zero_components` applies them numerically with stated tolerances.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from gait_mechanics.gaits.base import Gait

__all__ = ['SymmetryFinding', 'curve_symmetry', 'function_parity', 'predict_zero_components']

#: A curve counts as symmetric when sigma(C) matches C to this distance (base units).
CURVE_TOL = 1e-6
#: A function counts as even/odd when |F(sigma p) -+ F(p)| <= PARITY_RTOL max|F| near C.
PARITY_RTOL = 1e-8


def _reflections(c: np.ndarray) -> dict[str, np.ndarray]:
    """Return the affine reflections (as 3x3 matrices) about lines through c."""
    mats = {
        'a2 = a1': np.array([[0.0, 1.0], [1.0, 0.0]]),
        'a2 = -a1': np.array([[0.0, -1.0], [-1.0, 0.0]]),
        'a1 = const': np.array([[-1.0, 0.0], [0.0, 1.0]]),
        'a2 = const': np.array([[1.0, 0.0], [0.0, -1.0]]),
    }
    out = {}
    for name, M in mats.items():
        T = np.eye(3)
        T[:2, :2] = M
        T[:2, 2] = c - M @ c
        out[name] = T
    return out


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    den = np.maximum(np.einsum('ij,ij->j', ab, ab), 1e-300)
    u = np.clip(np.einsum('ij,ij->j', p - a, ab) / den, 0.0, 1.0)
    return np.linalg.norm(p - (a + u * ab), axis=0)


def curve_symmetry(gait: Gait, T: np.ndarray, samples: int = 360,
                   dense: int = 20000) -> str | None:
    """
    Return 'same', 'reversed' or None: how the reflection T maps the closed gait to itself.

    Every reflected sample must lie on the curve (distance to the densely sampled polyline
    below CURVE_TOL), and the reflected tangents must all be parallel ('same') or all
    anti-parallel ('reversed') to the curve's tangents there.

    :param gait: a closed gait with a 2-D base.
    :param T: 3x3 affine reflection.
    :param samples: reflected samples tested.
    :param dense: samples of the polyline the images are compared with.
    """
    from scipy.spatial import cKDTree

    td = np.linspace(0.0, float(gait.period), dense, endpoint=False)
    poly = gait.r(td)
    tang = gait.r_dot(td)
    tree = cKDTree(poly.T)
    t = np.linspace(0.0, float(gait.period), samples, endpoint=False) + 0.37 * float(
        gait.period) / samples
    img = T[:2, :2] @ gait.r(t) + T[:2, 2:3]
    img_d = T[:2, :2] @ gait.r_dot(t)
    _, j = tree.query(img.T)
    prev, nxt = (j - 1) % dense, (j + 1) % dense
    dist = np.minimum(_segment_distance(img, poly[:, prev], poly[:, j]),
                      _segment_distance(img, poly[:, j], poly[:, nxt]))
    if np.max(dist) > CURVE_TOL:
        return None
    moving = np.linalg.norm(img_d, axis=0) > 1e-6 * (1.0 + np.max(np.abs(img_d)))
    cos = np.einsum('ij,ij->j', img_d[:, moving], tang[:, j[moving]]) / (
        np.linalg.norm(img_d[:, moving], axis=0) * np.linalg.norm(tang[:, j[moving]], axis=0))
    if np.all(cos > 0.999):
        return 'same'
    if np.all(cos < -0.999):
        return 'reversed'
    return None


def function_parity(model: Any, gait: Gait, T: np.ndarray, samples: int = 400) -> list[str]:
    """Return 'even', 'odd' or 'none' per height function, tested near the gait."""
    t = np.linspace(0.0, float(gait.period), samples, endpoint=False)
    r = gait.r(t)
    c = np.mean(r, axis=1, keepdims=True)
    pts = np.concatenate([r, c + 0.5 * (r - c), c + 0.9 * (r - c)], axis=1)
    img = T[:2, :2] @ pts + T[:2, 2:3]
    F = np.asarray(model.height(pts))
    Fi = np.asarray(model.height(img))
    out = []
    for i in range(F.shape[0]):
        scale = max(float(np.max(np.abs(F[i]))), 1e-300)
        if np.max(np.abs(Fi[i] - F[i])) <= PARITY_RTOL * scale:
            out.append('even')
        elif np.max(np.abs(Fi[i] + F[i])) <= PARITY_RTOL * scale:
            out.append('odd')
        else:
            out.append('none')
    return out


@dataclass(frozen=True)
class SymmetryFinding:
    """
    One reflection that applies to a gait.

    :param line: the reflection line ('a2 = a1', ...), through the gait's centre.
    :param curve: 'same' or 'reversed' (sense of traversal after reflection).
    :param parity: 'even'/'odd'/'none' per height function.
    :param zero: indices of the I_GEO components this reflection forces to zero.
    """

    line: str
    curve: str
    parity: tuple[str, ...]
    zero: tuple[int, ...]


def predict_zero_components(model: Any, gait: Gait) -> tuple[set[int], list[SymmetryFinding]]:
    """
    Predict the vanishing components of I_GEO from the symmetries (Section 6.2.1).

    :param model: a CompiledModel with a 2-D base.
    :param gait: a closed gait.
    :returns: ``(indices predicted zero, the findings)``.
    """
    c = np.mean(gait.sample(720)[1][:, :-1], axis=1)
    findings = []
    zero: set[int] = set()
    for line, T in _reflections(c).items():
        kind = curve_symmetry(gait, T)
        if kind is None:
            continue
        parity = tuple(function_parity(model, gait, T))
        rule = 'even' if kind == 'same' else 'odd'
        z = tuple(i for i, p in enumerate(parity) if p == rule)
        zero.update(z)
        findings.append(SymmetryFinding(line, kind, parity, z))
    return zero, findings
