"""
``gaitctl demo``: the suite's main job, end to end on the mock robots (the README's demo).

For each robot: start the suite with the mock bridge (``gaitctl up ROBOT --mock``), record
every suite topic while requesting a gait through the ExecuteGait action (``gaitctl execute
--record``), stop, analyse the bag (``gaitctl analyze``) and print the predicted vs simulated
net motion per cycle. Every step is a real ``gaitctl`` process, as a user would run it; the
demo exits 0 only if every step worked and the prediction and the digital twin agree within the
tolerance, and it leaves no process behind.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
import contextlib
from dataclasses import dataclass
import json
import math
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time
from typing import Any

__all__ = ['DEFAULT_RUNS', 'DemoRun', 'register', 'run_demo']


@dataclass(frozen=True)
class DemoRun:
    """One experiment of the demo: a robot, a library gait and a number of cycles."""

    robot: str
    gait: str
    cycles: int
    why: str
    #: Largest relative difference per cycle for this run (None: the demo's --tolerance).
    tolerance: float | None = None
    #: What produced the measured motion.
    twin: str = 'digital twin'


#: The README demo: the thesis' kinodynamic rotation gait (KD phi3 of Table 7.14 with the
#: sign fix of erratum 19) on the Ch. 8 variable inertia snakeboard, then the pivoting
#: snake's square gait (Table 7.5, erratum 8) on the LEGO pivoting snake.
DEFAULT_RUNS: tuple[DemoRun, ...] = (
    DemoRun('vi_snakeboard', 'ch8_KD_phi3', 3,
            'KD phi3 (Table 7.14, erratum 19) on the Ch. 8 robot: rotation towards +theta'),
    DemoRun('lego_pivoting_snake', 'phi1', 3,
            'square gait (Table 7.5, erratum 8): reorientation of the pivoting snake'),
    # Physics the suite did not derive: MuJoCo on a model built from the description. The
    # contacts' creep (first order in the 1 ms step) costs 1-1.5 % here (docs/physics.md).
    DemoRun('sim_vi_snakeboard_mujoco', 'KD_phi1', 2,
            'KD phi1 (Table 7.14) on the VI snakeboard in MuJoCo: physics, not the reduction',
            tolerance=0.03, twin='MuJoCo'),
)


class DemoError(RuntimeError):
    """A step of the demo failed; the message says which and why."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``demo`` verb."""
    parser = subparsers.add_parser(
        'demo', help='run the end-to-end demo on the mock robots (record, execute, analyse)',
        description='Start the suite on each demo robot with the mock bridge, record, '
                    'execute a thesis gait by the action, analyse the bag and compare the '
                    'prediction with the digital twin.')
    parser.add_argument('--out', type=Path, default=None, metavar='DIR',
                        help='output directory (default out/demo-YYYYmmdd-HHMMSS)')
    parser.add_argument('--tolerance', type=float, default=0.02,
                        help='largest relative difference predicted vs simulated (default 2%%)')
    parser.add_argument('--robot', action='append', default=[], metavar='ROBOT',
                        help='run only these demo robots (repeatable)')
    parser.set_defaults(func=_main)


def _gaitctl() -> list[str]:
    exe = shutil.which('gaitctl')
    return [exe] if exe else [sys.executable, '-m', 'gait_bringup.gaitctl']


@contextlib.contextmanager
def _background(argv: list[str], log: Path) -> Iterator[subprocess.Popen[bytes]]:
    """Run ``argv`` in its own process group; on exit stop it (SIGINT, SIGTERM, SIGKILL)."""
    with open(log, 'wb') as out:
        proc = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
        try:
            yield proc
        finally:
            _stop(proc)


def _stop(proc: subprocess.Popen[bytes], timeout: float = 10.0) -> int | None:
    for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
        if proc.poll() is not None:
            break
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, sig)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(wait)
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    return proc.returncode


def _run(args: list[str], what: str, timeout: float) -> subprocess.CompletedProcess[str]:
    result = subprocess.run([*_gaitctl(), *args], capture_output=True, text=True,
                            timeout=timeout, check=False)
    if result.returncode != 0:
        detail = (result.stderr or result.stdout).strip().splitlines()
        raise DemoError(f'{what} failed (gaitctl {" ".join(args)}): '
                        f'{detail[-1] if detail else "exit " + str(result.returncode)}')
    return result


def _wait_for_suite(robot: str, up: subprocess.Popen[bytes], log: Path) -> None:
    """Wait until the planner answers ``list_gaits`` for the robot (its nodes are up)."""
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline:
        if up.poll() is not None:
            raise DemoError(f'gaitctl up {robot} exited with {up.returncode}: '
                            f'{log.read_text(errors="replace")[-400:]}')
        result = subprocess.run([*_gaitctl(), 'list', robot, '--json', '--timeout', '5'],
                                capture_output=True, text=True, timeout=30, check=False)
        if result.returncode == 0:
            return
    raise DemoError(f'the suite for {robot} did not come up within 60 s (see {log}).')


def _relative_error(predicted: list[float], measured: list[float]) -> float:
    scale = max(1e-9, math.sqrt(sum(p * p for p in predicted)))
    return math.sqrt(sum((p - m) ** 2 for p, m in zip(predicted, measured, strict=True))) / scale


def run_one(run: DemoRun, out: Path, tolerance: float) -> dict[str, Any]:
    """
    Run one demo experiment and return its summary (the analysis' JSON plus the verdict).

    :raises DemoError: When a step fails or the prediction and the twin disagree.
    """
    out.mkdir(parents=True, exist_ok=True)
    bag = out / 'bag'
    print(f'== {run.robot}: {run.gait} x {run.cycles} cycles, {run.why}', flush=True)
    with _background([*_gaitctl(), 'up', run.robot, '--mock'], out / 'suite.log') as up:
        _wait_for_suite(run.robot, up, out / 'suite.log')
        # execute --record runs a recorder_node for the execution; it stores the planner's
        # latched ~/prediction (cycles, period, approach and each cycle's predicted
        # displacement) in the bag, so the bag explains itself.
        result = json.loads(_run(['execute', run.robot, run.gait, '--cycles', str(run.cycles),
                                  '--record', str(bag), '--json'], 'execution', 600).stdout)
        if not result.get('success'):
            raise DemoError(f'execution failed: {result.get("message")}')
    analysis_dir = out / 'analysis'
    summary = json.loads(_run(['analyze', str(bag), '--out', str(analysis_dir), '--json'],
                              'analysis', 300).stdout)
    summary['execute_result'] = result
    summary['plan_message'] = result.get('message', '')  # the planner's account of the plan
    (out / 'demo_summary.json').write_text(json.dumps(summary, indent=2))
    return summary


def _print_table(run: DemoRun, summary: dict[str, Any]) -> float:
    coords = summary.get('fiber_coordinates') or []
    print(f'   per cycle, predicted vs simulated ({run.twin}) net motion in {coords}:')
    worst = 0.0
    for cycle in summary.get('cycles', []):
        pred, meas = cycle['predicted'], cycle['measured']
        if meas is None:  # no odometry covers this cycle: a failure, said as such
            print(f'   cycle {cycle["index"]}: no odometry recorded over this cycle')
            worst = math.inf
            continue
        err = _relative_error(pred, meas)
        worst = max(worst, err)
        print(f'   cycle {cycle["index"]}: predicted '
              + ' '.join(f'{v:+.4f}' for v in pred) + '   simulated '
              + ' '.join(f'{v:+.4f}' for v in meas) + f'   diff {100 * err:.2f} %')
    return worst


def run_demo(out: Path, runs: tuple[DemoRun, ...], tolerance: float) -> int:
    """Run every demo experiment; return 0 only if all worked and agreed within tolerance."""
    failures = []
    for run in runs:
        try:
            summary = run_one(run, out / run.robot, tolerance)
        except (DemoError, subprocess.TimeoutExpired, json.JSONDecodeError, KeyError) as err:
            print(f'   FAILED: {err}', flush=True)
            failures.append(run.robot)
            continue
        worst = _print_table(run, summary)
        limit = tolerance if run.tolerance is None else run.tolerance
        verdict = 'ok' if worst <= limit else 'MISMATCH'
        print(f'   largest difference {100 * worst:.2f} % (tolerance {100 * limit:.0f} %): '
              f'{verdict}')
        print(f'   bag: {out / run.robot / "bag"}   figures: {out / run.robot / "analysis"}')
        if worst > limit:
            failures.append(run.robot)
    if failures:
        print(f'demo: FAILED for {", ".join(failures)}', flush=True)
        return 1
    print(f'demo: every experiment worked; results in {out}', flush=True)
    return 0


def _main(args: argparse.Namespace) -> int:
    out = args.out or Path('out') / time.strftime('demo-%Y%m%d-%H%M%S')
    runs = DEFAULT_RUNS
    if args.robot:
        known = {r.robot for r in DEFAULT_RUNS}
        unknown = sorted(set(args.robot) - known)
        if unknown:
            print(f'gaitctl demo: unknown demo robot {unknown[0]!r}; known: '
                  f'{", ".join(sorted(known))}.', file=sys.stderr)
            return 2
        runs = tuple(r for r in DEFAULT_RUNS if r.robot in args.robot)
    return run_demo(out, runs, args.tolerance)
