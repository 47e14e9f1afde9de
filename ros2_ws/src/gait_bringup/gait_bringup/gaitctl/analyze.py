"""``gaitctl analyze DIR``: predicted vs measured motion of a recorded experiment."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
from typing import Any

from gait_bringup.gaitctl._args import count, non_negative_seconds, seconds

__all__ = ['analyze', 'format_table', 'register']


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``analyze`` verb."""
    parser = subparsers.add_parser(
        'analyze', help='compare predicted and measured motion in a recorded bag',
        description='Per cycle predicted vs measured (odometry) net displacement, per joint '
                    'tracking error, executor timing; figures (PNG, SVG) and summary.json.')
    parser.add_argument('bag', type=Path, metavar='DIR', help='bag directory')
    parser.add_argument('-o', '--out', type=Path, default=None, metavar='DIR',
                        help='output directory (default: DIR_analysis next to the bag)')
    parser.add_argument('--json', action='store_true', help='print the summary as JSON')
    parser.add_argument('--cycles', type=count, default=None, help='number of gait cycles')
    parser.add_argument('--period', type=seconds, default=None, metavar='S',
                        help='seconds per cycle')
    parser.add_argument('--approach', type=non_negative_seconds, default=None, metavar='S',
                        help='seconds of approach before the first cycle')
    parser.add_argument('--no-figures', action='store_true', help='skip the figures')
    parser.set_defaults(func=analyze)


def _vec(values: Any) -> str:
    if values is None:
        return 'n/a'
    return '(' + ', '.join(f'{v:+.4f}' for v in values) + ')'


def format_table(summary: dict[str, Any]) -> str:
    """Return the human-readable report of an analysis summary (``AnalysisResult.to_dict``)."""
    coords = ', '.join(summary['fiber_coordinates'])
    lines = [f'bag: {summary["bag"]}  ({summary["duration"]:.2f} s)',
             f'net displacement per cycle ({coords}), cycles from {summary["cycle_source"]}:',
             f'{"cycle":>5}  {"predicted":<30} {"measured":<30} difference']
    for c in summary['cycles']:
        lines.append(f'{c["index"]:>5}  {_vec(c["predicted"]):<30} {_vec(c["measured"]):<30} '
                     f'{_vec(c["difference"])}')
    lines.append(f'{"net":>5}  {_vec(summary["predicted_net"]):<30} '
                 f'{_vec(summary["measured_net"]):<30} {_vec(summary["net_difference"])}   '
                 '(over the cycles)')
    if summary['predicted_execution_net'] is not None or summary['measured_execution_net']:
        lines.append(f'{"all":>5}  {_vec(summary["predicted_execution_net"]):<30} '
                     f'{_vec(summary["measured_execution_net"]):<30} '
                     f'{_vec(summary["execution_difference"])}   (whole execution, approach '
                     'included)')
    if summary['net_relative_error'] is not None:
        error = 100 * summary['net_relative_error']
        lines.append(f'relative error of the net motion over the cycles: {error:.2f} %')
    if summary['joints']:
        lines.append('joint tracking (measured - commanded): ' + '; '.join(
            f'{j["name"]} rms {j["rms"]:.4f} max {j["max"]:.4f}' for j in summary['joints']))
    if summary['executor']:
        e = summary['executor']
        lines.append(f'executor: {e["rate_hz"]:.0f} Hz, {e["ticks"]:.0f} ticks, '
                     f'{e["misses"]:.0f} misses, lateness p50 {1e3 * e["lateness_p50"]:.3f} ms '
                     f'p99 {1e3 * e["lateness_p99"]:.3f} ms max {1e3 * e["lateness_max"]:.3f} ms')
    if summary['command_intervals']:
        c = summary['command_intervals']
        lines.append(f'/joint_commands received at {c["rate_hz"]:.1f} Hz, interval p50 '
                     f'{1e3 * c["p50"]:.3f} ms p99 {1e3 * c["p99"]:.3f} ms')
    lines += [f'warning: {w}' for w in summary['warnings']]
    lines += [f'figure: {f}' for f in summary['figures'] if f.endswith('.png')]
    return '\n'.join(lines)


def analyze(args: argparse.Namespace) -> int:
    """Analyse the bag, write the outputs, print the report; 1 on a bad bag."""
    from gait_experiments.analysis_figures import analyze_to_dir
    from gait_experiments.bag import BagError

    try:
        result = analyze_to_dir(args.bag, args.out, figures=not args.no_figures,
                                cycles=args.cycles, period=args.period, approach=args.approach)
    except BagError as err:
        print(f'gaitctl analyze: {err}', file=sys.stderr)
        return 1
    summary = result.to_dict()
    if args.json:
        json.dump(summary, sys.stdout, indent=2)
        sys.stdout.write('\n')
    else:
        print(format_table(summary))
    return 0
