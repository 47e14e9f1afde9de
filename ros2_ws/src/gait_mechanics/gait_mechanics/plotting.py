"""
Figures of the gait analysis: height/gamma maps with gaits, connections, body paths.

matplotlib is imported inside the functions only (the mechanics core never imports it at
import time) and uses the non-interactive Agg backend.

- :func:`plot_functions`: contour maps of the height functions (``what='height'``) or the
  gamma functions (``what='gamma'``, Gamma_bar^i Sigma, a normalisation-invariant product)
  over the base space, the zero level sets, the gait, and the regions the gait encloses
  shaded by the sign of their contribution w F (w the winding number), as Figs. 7.2-7.37.
- :func:`plot_connection`: the components A^i_j of the connection.
- :func:`plot_path`: the robot's bodies in the plane at intervals along the cycles.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from gait_mechanics.errors import GaitError
from gait_mechanics.gaits.base import Gait

__all__ = ['plot_connection', 'plot_functions', 'plot_path', 'winding_number']


def _plt() -> Any:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _save(plt: Any, fig: Any, out: Path) -> Path:
    """
    Write ``fig`` to ``out`` (creating its directory) and close it.

    :raises GaitError: when the file cannot be written (naming the file and the reason).
    """
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=60)
    except OSError as err:
        raise GaitError(f'cannot write the figure {str(out)!r}: '
                        f'{err.strerror or type(err).__name__}.') from err
    finally:
        plt.close(fig)
    return out


def winding_number(curve: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """
    Return the winding number of the closed polyline ``curve`` (2, N) about points (x, y).

    :param curve: vertices (2, N); the last joins the first.
    :param x: abscissae, any shape.
    :param y: ordinates, same shape.
    :returns: integer array of the shape of x.
    """
    px, py = curve
    total = np.zeros(np.shape(x))
    for k in range(px.size):
        ax, ay = px[k] - x, py[k] - y
        bx, by = px[(k + 1) % px.size] - x, py[(k + 1) % px.size] - y
        total += np.arctan2(ax * by - ay * bx, ax * bx + ay * by)
    return np.rint(total / (2.0 * math.pi)).astype(int)


def _ranges(model: Any, gaits: list[Gait]) -> list[tuple[float, float]]:
    out = []
    for i in range(int(model.m)):
        lo, hi = -math.pi, math.pi
        if gaits:
            vals = np.concatenate([g.sample(200)[1][i] for g in gaits])
            span = max(float(np.ptp(vals)), 0.5)
            lo = min(lo, float(np.min(vals)) - 0.15 * span)
            hi = max(hi, float(np.max(vals)) + 0.15 * span)
        out.append((lo, hi))
    return out


def _masked(fn: Any, r: np.ndarray) -> Any:
    """Evaluate ``fn(r)`` with singular shapes masked as NaN when the model supports it."""
    try:
        return fn(r, on_singular='nan')
    except TypeError:
        return fn(r)


def _values(model: Any, what: str, r: np.ndarray) -> np.ndarray:
    if what == 'height':
        vals = np.asarray(_masked(model.height, r))
        if vals.ndim == 0:  # a 1-D base has no height functions (no 2-form)
            return np.zeros((int(model.l), *np.shape(r)[1:]))
        return vals
    if what == 'gamma':
        G = _masked(model.gamma, r) if hasattr(model, 'gamma') else None
        if G is None:
            raise GaitError(f'{model.system_id} has no gamma functions (no momentum).')
        return np.asarray(G)
    raise GaitError(f"what must be 'height' or 'gamma', got {what!r}.")


def _labels(model: Any) -> list[str]:
    names = list(model.base_coordinates)
    return names


def plot_functions(model: Any, gaits: list[Gait], out: str | Path, *, what: str = 'height',
                   grid: int = 161, title: str | None = None) -> Path:
    """
    Draw the height (or gamma) functions with the gaits and their enclosed regions.

    :param model: a CompiledModel.
    :param gaits: gaits to draw (may be empty).
    :param out: output file (.png or .svg).
    :param what: 'height' or 'gamma'.
    :param grid: grid points per axis.
    :param title: figure title.
    :returns: the written path.
    """
    plt = _plt()
    out = Path(out)
    m, nl = int(model.m), int(model.l)
    coords = list(model.fiber_coordinates)
    names = _labels(model)
    if m == 1:
        lo, hi = _ranges(model, gaits)[0]
        a = np.linspace(lo, hi, 400)
        vals = _values(model, what, a[None, :]).reshape(nl, -1)
        fig, axes = plt.subplots(1, nl, figsize=(4 * nl, 3.2), squeeze=False)
        for i in range(nl):
            ax = axes[0, i]
            ax.plot(a, vals[i], 'k-')
            ax.axhline(0.0, color='0.6', lw=0.8)
            for g in gaits:
                seg = g.sample(200)[1][0]
                ax.axvspan(float(np.min(seg)), float(np.max(seg)), color='tab:orange',
                           alpha=0.3)
            ax.set_xlabel(names[0])
            ax.set_title(f'{what} {i + 1} ({coords[i]})')
    else:
        pairs = [(0, 1)] if m == 2 else [(0, 1), (0, 2), (1, 2)]
        rng = _ranges(model, gaits)
        fig, axes = plt.subplots(len(pairs), nl, figsize=(4 * nl, 3.6 * len(pairs)),
                                 squeeze=False)
        for p, (j, k) in enumerate(pairs):
            xs = np.linspace(*rng[j], grid)
            ys = np.linspace(*rng[k], grid)
            X, Y = np.meshgrid(xs, ys)
            base = np.zeros((m, *X.shape))
            if m == 3:
                other = 3 - j - k
                centre = np.mean(gaits[0].sample(100)[1][other]) if gaits else 0.0
                base[other] = centre
            base[j], base[k] = X, Y
            with np.errstate(all='ignore'):
                vals = _values(model, what, base)
            if m == 3:
                vals = vals[:, p]
            for i in range(nl):
                ax = axes[p, i]
                Z = np.where(np.isfinite(vals[i]), vals[i], np.nan)
                lim = np.nanpercentile(np.abs(Z), 98) or 1.0
                ax.contourf(X, Y, np.clip(Z, -lim, lim), levels=21, cmap='RdBu_r',
                            vmin=-lim, vmax=lim)
                ax.contour(X, Y, Z, levels=[0.0], colors='k', linewidths=1.0)
                for g in gaits:
                    curve = g.sample(400)[1][[j, k]]
                    w = winding_number(curve[:, :-1], X, Y)
                    contrib = np.sign(w * np.nan_to_num(Z))
                    if np.any(w != 0):
                        ax.contourf(X, Y, contrib, levels=[-1.5, -0.5, 0.5, 1.5],
                                    colors=['tab:blue', 'none', 'tab:red'], alpha=0.35)
                    ax.plot(curve[0], curve[1], 'k-', lw=1.6)
                    ax.plot(curve[0, 0], curve[1, 0], 'ko', ms=4)
                    mid = curve.shape[1] // 8
                    ax.annotate('', xy=curve[:, mid + 1], xytext=curve[:, mid],
                                arrowprops={'arrowstyle': '->', 'color': 'k'})
                ax.set_xlabel(names[j])
                ax.set_ylabel(names[k])
                ax.set_title(f'{what} {i + 1} ({coords[i]})')
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return _save(plt, fig, out)


def plot_connection(model: Any, out: str | Path, *, grid: int = 121) -> Path:
    """Draw every component A^i_j of the connection over the base space."""
    plt = _plt()
    out = Path(out)
    m, nl = int(model.m), int(model.l)
    rng = _ranges(model, [])
    fig, axes = plt.subplots(nl, m, figsize=(3.6 * m, 3.0 * nl), squeeze=False)
    if m == 1:
        a = np.linspace(*rng[0], 400)
        A = np.asarray(_masked(model.A, a[None, :]))
        for i in range(nl):
            axes[i, 0].plot(a, A[i, 0], 'k-')
            axes[i, 0].set_title(f'A^{i + 1}_1')
    else:
        X, Y = np.meshgrid(np.linspace(*rng[0], grid), np.linspace(*rng[1], grid))
        base = np.zeros((m, *X.shape))
        base[0], base[1] = X, Y
        with np.errstate(all='ignore'):
            A = np.asarray(_masked(model.A, base))
        for i in range(nl):
            for j in range(m):
                Z = A[i, j]
                lim = np.nanpercentile(np.abs(Z), 98) or 1.0
                axes[i, j].contourf(X, Y, np.clip(Z, -lim, lim), levels=21, cmap='RdBu_r')
                axes[i, j].set_title(f'A^{i + 1}_{j + 1}')
    fig.tight_layout()
    return _save(plt, fig, out)


def plot_path(model: Any, result: Any, out: str | Path, *, snapshots: int = 8) -> Path:
    """
    Draw the robot's bodies at intervals along a simulation, and the fiber trajectory.

    :param model: the CompiledModel used for ``result``.
    :param result: a SimulationResult (dense t, r, g).
    :param out: output file.
    :param snapshots: snapshots per run (first in grey, last in black).
    :returns: the written path.
    """
    from gait_mechanics.simulate import _full_dynamics

    plt = _plt()
    out = Path(out)
    dyn = _full_dynamics(model.system_id, tuple(sorted(model.parameters.items())))
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4.2))
    q = np.vstack([result.g.T, result.r])
    pos = dyn.positions(q)  # (B, dim, N)
    idx = np.linspace(0, result.t.size - 1, snapshots).astype(int)
    for n, k in enumerate(idx):
        shade = 0.75 * (1 - n / max(1, len(idx) - 1))
        P = pos[:, :, k]
        ax0.plot(P[:, 0], P[:, 1], '-o', color=str(shade), ms=3, lw=1.5)
    if model.group.name == 'SE(2)':
        ax0.plot(result.g[:, 0], result.g[:, 1], 'r-', lw=0.8, label='body frame')
        ax0.legend(loc='best', fontsize=8)
    ax0.set_aspect('equal', adjustable='datalim')
    ax0.set_title(f'{result.system} {result.gait}: bodies over {result.cycles} cycle(s)')
    ax0.set_xlabel('x')
    ax0.set_ylabel('y' if model.group.name != 'SO(3)' else 'y (top view)')
    for i, name in enumerate(result.fiber_coordinates):
        ax1.plot(result.t, result.g[:, i], label=name)
    ax1.set_xlabel('t [s]')
    ax1.legend(loc='best', fontsize=8)
    ax1.set_title('fiber variables')
    fig.tight_layout()
    return _save(plt, fig, out)
