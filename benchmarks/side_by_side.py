"""
Run this tree's benchmarks against two builds in one run: an earlier commit and this tree.

    scripts/env python benchmarks/side_by_side.py --base f33f1aa [--rounds 2]
        [--bench gaits,nodes] [--nodes-args "--calls 100 --duration 10"]

The base commit is checked out (detached) under ``.cache/bench/<sha>`` and built with its own
``scripts/setup``; it shares this tree's ``.venv`` when both pin the same requirements, else
its setup makes its own. Each benchmark script of *this* tree is the instrument: it runs once
per build and round, alternating base and this tree, with ``GAIT_BENCH_ROOT`` naming the tree
whose nodes it starts and that tree's ``scripts/env`` providing the Python packages. The
figures of each run are read from its printed lines, and the table shows the median over the
rounds of each figure for both builds and their ratio (this tree / base; below 1 is faster).
Every raw output is kept in ``.cache/bench/side_by_side.log``. Prints figures only.
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from collections.abc import Callable
import os
from pathlib import Path
import re
import shlex
import statistics
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]
REQUIREMENTS = ('python.txt', 'dev.txt', 'ros.txt', 'constraints.txt')

Figures = dict[str, float]


def _git(*args: str, cwd: Path = ROOT) -> str:
    return subprocess.run(['git', *args], cwd=cwd, check=True, capture_output=True,
                          text=True).stdout.strip()


def prepare_base(ref: str) -> Path:
    """Check out and build ``ref`` under .cache/bench; return its tree."""
    sha = _git('rev-parse', '--verify', f'{ref}^{{commit}}')
    tree = ROOT / '.cache' / 'bench' / sha[:12]
    if not (tree / '.git').exists():
        tree.parent.mkdir(parents=True, exist_ok=True)
        _git('worktree', 'add', '--detach', str(tree), sha)
    same = all((ROOT / 'requirements' / f).read_bytes() == (tree / 'requirements' / f).read_bytes()
               for f in REQUIREMENTS if (ROOT / 'requirements' / f).exists())
    venv = tree / '.venv'
    if same and not venv.exists():
        venv.symlink_to(ROOT / '.venv')
    print(f'side_by_side: building {ref} ({sha[:12]}) in {tree}', file=sys.stderr)
    subprocess.run([str(tree / 'scripts' / 'setup')], cwd=tree, check=True,
                   stdout=subprocess.DEVNULL)
    return tree


def _number(text: str) -> float:
    return float(text)


def parse_gaits(out: str) -> Figures:
    """Reduced and full ms per cycle per system from bench_gaits' table."""
    figures: Figures = {}
    for line in out.splitlines():
        m = re.match(r'(\w+)\s+(\S+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)', line)
        if m and m.group(1) != 'system':
            figures[f'gaits {m.group(1)} reduced ms'] = _number(m.group(3))
            figures[f'gaits {m.group(1)} full ms'] = _number(m.group(4))
    return figures


def parse_nodes(out: str) -> Figures:
    """The p50 figures of bench_nodes' sections."""
    figures: Figures = {}
    section = ''
    for line in out.splitlines():
        if line.startswith('== '):
            section = line
        m = re.match(r'(\S+)\s+\S+\s+\S+\s+p50\s+([\d.]+) ms', line)
        if section.startswith('== PlanGait') and m:
            figures[f'PlanGait {m.group(1)} p50 ms'] = _number(m.group(2))
        m = re.match(r'\s*(\d+) Hz executor: lateness p50 ([\d.]+) ms.*p50 ratio ([\d.]+)x', line)
        if m:
            figures[f'executor {m.group(1)} Hz lateness p50 ms'] = _number(m.group(2))
            figures[f'executor {m.group(1)} Hz p50 / bare loop'] = _number(m.group(3))
        m = re.search(r'through the mock bridge.*answered, p50\s+([\d.]+) ms', line)
        if m:
            figures['mock command -> joint_states p50 ms'] = _number(m.group(1))
        m = re.search(r'first streamed command .*first goal ([\d.]+) ms; next \d+: p50\s+([\d.]+)',
                      line)
        if m:
            figures['ExecuteGait accepted -> first command, first goal ms'] = _number(m.group(1))
            figures['ExecuteGait accepted -> first command, p50 ms'] = _number(m.group(2))
    return figures


BENCHES: dict[str, tuple[str, Callable[[str], Figures]]] = {
    'gaits': ('bench_gaits.py', parse_gaits),
    'nodes': ('bench_nodes.py', parse_nodes),
}


def run(tree: Path, script: str, extra: list[str], log: object) -> str:
    """Run this tree's ``script`` in ``tree``'s environment; return its output."""
    env = dict(os.environ, GAIT_BENCH_ROOT=str(tree), MPLBACKEND='Agg')
    argv = [str(tree / 'scripts' / 'env'), 'python', str(ROOT / 'benchmarks' / script), *extra]
    proc = subprocess.run(argv, cwd=tree, env=env, capture_output=True, text=True,
                          timeout=3600)
    print(f'\n##### {tree} {script} {" ".join(extra)} (exit {proc.returncode})\n{proc.stdout}'
          f'\n{proc.stderr[-4000:]}', file=log, flush=True)
    return proc.stdout


def main() -> None:
    """Run the benchmarks on both builds and print the side-by-side table."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--base', required=True, help='the earlier commit (any git ref)')
    parser.add_argument('--rounds', type=int, default=2)
    parser.add_argument('--bench', default='gaits,nodes')
    parser.add_argument('--gaits-args', default='')
    parser.add_argument('--nodes-args', default='--calls 100 --duration 10')
    args = parser.parse_args()
    base = prepare_base(args.base)
    here = ROOT
    subprocess.run([str(ROOT / 'scripts' / 'setup')], cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL)
    results: dict[tuple[str, str], list[float]] = defaultdict(list)
    order: list[str] = []
    log_path = ROOT / '.cache' / 'bench' / 'side_by_side.log'
    with log_path.open('w') as log:
        for k in range(args.rounds):
            for name in args.bench.split(','):
                script, parse = BENCHES[name]
                extra = shlex.split(getattr(args, f'{name}_args'))
                for label, tree in (('base', base), ('this', here)):
                    print(f'side_by_side: round {k + 1} {name} on {label}', file=sys.stderr)
                    for key, value in parse(run(tree, script, extra, log)).items():
                        if key not in order:
                            order.append(key)
                        results[(key, label)].append(value)
    dirty = ' + changes' if _git('status', '--short') else ''
    print(f'\nbase = {args.base} ({_git("rev-parse", "--short", "HEAD", cwd=base)}), this = '
          f'{_git("rev-parse", "--short", "HEAD")}{dirty}; median of {args.rounds} rounds, '
          f'alternating; '
          f'raw output in {log_path}')
    print(f'{"figure":58s} {"base":>10s} {"this":>10s} {"this/base":>9s}')
    for key in order:
        b, t = results.get((key, 'base')), results.get((key, 'this'))
        mb = statistics.median(b) if b else float('nan')
        mt = statistics.median(t) if t else float('nan')
        ratio = mt / mb if b and t and mb else float('nan')
        print(f'{key:58s} {mb:10.3f} {mt:10.3f} {ratio:9.2f}')


if __name__ == '__main__':
    main()
