"""
Figures of an experiment analysis (PNG and SVG): joint tracking, body path, cycle bars.

matplotlib is imported inside :func:`write_figures` (with the non-interactive Agg backend),
so importing this module costs nothing.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from gait_mechanics.lie import SE2
from gait_mechanics.poses import compose, relative_path
import numpy as np

from .analysis import AnalysisResult, se2_relative, Series

__all__ = ['analyze_to_dir', 'write_figures']


def _save(fig: Any, out: Path, stem: str) -> list[str]:
    paths = []
    for ext in ('png', 'svg'):
        target = out / f'{stem}.{ext}'
        fig.savefig(target, dpi=120 if ext == 'png' else None, bbox_inches='tight')
        paths.append(str(target))
    return paths


def _draw_body(ax: Any, pose: np.ndarray, size: float, color: str) -> None:
    """Draw the body as an oriented rectangle with a heading tick at ``pose``."""
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    half_l, half_w = size / 2, size / 4
    corners = np.array([[half_l, half_w], [-half_l, half_w], [-half_l, -half_w],
                        [half_l, -half_w], [half_l, half_w]])
    world = corners @ np.array([[c, s], [-s, c]]) + np.array([x, y])
    ax.plot(world[:, 0], world[:, 1], color=color, lw=1.0)
    ax.plot([x, x + c * half_l * 1.4], [y, y + s * half_l * 1.4], color=color, lw=1.5)


def _relative_path(poses: np.ndarray) -> np.ndarray:
    if not len(poses):
        return poses
    return relative_path(SE2, poses)


def write_figures(result: AnalysisResult, series: Series, out: Path | str) -> list[str]:
    """
    Draw the three figures into ``out`` (created if needed); return the written file paths.

    - ``joint_tracking``: commanded and measured position of every joint over time.
    - ``body_path``: predicted and measured body path in the plane, from the start pose
      (body frame at the start), with the body drawn at the cycle boundaries.
    - ``cycle_displacement``: per-cycle predicted and measured net displacement.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written: list[str] = []

    names = [n for n in series.joint_names if n in series.cmd_q] or list(series.meas_q)
    rows = max(1, len(names))
    fig, axes = plt.subplots(rows, 1, figsize=(8, 1.8 * rows + 0.6), sharex=True,
                             squeeze=False)
    for ax, name in zip(axes[:, 0], names, strict=False):
        if name in series.cmd_q:
            ax.plot(series.cmd_t, series.cmd_q[name], label='commanded', lw=1.2)
        if name in series.meas_q:
            ax.plot(series.meas_t[name], series.meas_q[name], '--', label='measured', lw=1.0)
        ax.set_ylabel(f'{name}\n[rad]')
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc='upper right', fontsize='small')
    axes[-1, 0].set_xlabel('time since bag start [s]')
    fig.suptitle('Joint tracking: commanded vs measured')
    written += _save(fig, out, 'joint_tracking')
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.5, 6))
    measured = _relative_path(series.odom)
    predicted = _relative_path(series.path)
    extent = max([float(np.ptp(a[:, i])) for a in (measured, predicted) if len(a)
                  for i in (0, 1)] + [1e-3])
    size = 0.08 * extent
    if len(predicted):
        ax.plot(predicted[:, 0], predicted[:, 1], label='predicted', color='tab:blue')
    if len(measured):
        ax.plot(measured[:, 0], measured[:, 1], '--', label='measured (odometry)',
                color='tab:orange')
        boundaries = [result.cycles[0].t_start] + [c.t_end for c in result.cycles] \
            if result.cycles else [series.odom_t[0], series.odom_t[-1]]
        origin = series.odom[0]
        for t in boundaries:
            pose = np.array([np.interp(t, series.odom_t, series.odom[:, i]) for i in range(3)])
            _draw_body(ax, se2_relative(origin, pose), size, 'tab:orange')
    if len(predicted):
        _draw_body(ax, predicted[-1], size, 'tab:blue')
    if result.cycles and len(measured) and all(len(c.predicted) == len(result.fiber_coordinates)
                                               for c in result.cycles):
        # Predicted poses at the cycle ends, chained from the measured start of cycle 1.
        t0 = result.cycles[0].t_start
        pose = se2_relative(series.odom[0], [np.interp(t0, series.odom_t, series.odom[:, i])
                                             for i in range(3)])
        chain = [pose]
        for cycle in result.cycles:
            step = dict(zip(result.fiber_coordinates, cycle.predicted, strict=False))
            d = np.array([step.get('x', 0.0), step.get('y', 0.0), step.get('theta', 0.0)])
            pose = compose(SE2, pose, d)
            chain.append(pose)
        chain_a = np.array(chain)
        ax.plot(chain_a[:, 0], chain_a[:, 1], 'o:', color='tab:blue', ms=4,
                label='predicted cycle ends')
        for p in chain_a[1:]:
            _draw_body(ax, p, size, 'tab:blue')
    ax.set_aspect('equal', adjustable='datalim')
    ax.set_xlabel('x (start body frame)')
    ax.set_ylabel('y (start body frame)')
    ax.grid(alpha=0.3)
    ax.legend(loc='best', fontsize='small')
    ax.set_title('Body path: predicted vs measured')
    written += _save(fig, out, 'body_path')
    plt.close(fig)

    coords = list(result.fiber_coordinates)
    fig, axes = plt.subplots(1, len(coords), figsize=(3.2 * len(coords) + 1, 3.4),
                             squeeze=False)
    idx = np.arange(len(result.cycles))
    for j, (ax, coord) in enumerate(zip(axes[0], coords, strict=False)):
        pred = [c.predicted[j] if len(c.predicted) > j else np.nan for c in result.cycles]
        meas = [c.measured[j] if c.measured is not None else np.nan for c in result.cycles]
        ax.bar(idx - 0.2, pred, 0.4, label='predicted', color='tab:blue')
        ax.bar(idx + 0.2, meas, 0.4, label='measured', color='tab:orange')
        ax.set_xticks(idx, [str(c.index) for c in result.cycles])
        ax.set_xlabel('cycle')
        ax.set_title(f'net {coord} per cycle')
        ax.axhline(0.0, color='k', lw=0.6)
        ax.grid(alpha=0.3, axis='y')
    axes[0, 0].legend(fontsize='small')
    fig.tight_layout()
    written += _save(fig, out, 'cycle_displacement')
    plt.close(fig)
    return written


def analyze_to_dir(bag: Path | str, out: Path | str | None = None, *, figures: bool = True,
                   **kwargs: Any) -> AnalysisResult:
    """
    Analyse ``bag``, write ``summary.json`` and (optionally) the figures into ``out``.

    :param bag: The bag directory.
    :param out: Output directory (default: ``<bag>_analysis`` next to the bag).
    :param figures: Also draw the PNG and SVG figures.
    :param kwargs: ``cycles``, ``period``, ``approach`` for :func:`analyze_bag`.
    :returns: The result, with ``figures`` listing the written figure files.
    :raises BagError: When the bag cannot be analysed or ``out`` cannot be written.
    """
    import dataclasses
    import json

    from .analysis import analyze_bag, load_series
    from .bag.errors import BagError

    bag = Path(bag)
    out = Path(out) if out is not None else bag.with_name(bag.name + '_analysis')
    result = analyze_bag(bag, **kwargs)
    try:
        out.mkdir(parents=True, exist_ok=True)
        if figures:
            result = dataclasses.replace(
                result, figures=tuple(write_figures(result, load_series(bag), out)))
        (out / 'summary.json').write_text(json.dumps(result.to_dict(), indent=2) + '\n',
                                          encoding='utf-8')
    except OSError as err:
        raise BagError(f'cannot write the analysis into {str(out)!r}: {err}.') from err
    return result
