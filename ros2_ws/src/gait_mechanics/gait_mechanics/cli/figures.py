"""
``gaitplan figures --out DIR`` and ``gaitplan docs --out DOCS``: the library's figures and table.

``figures`` draws, for every system, the height (and gamma) maps with each library gait and
each gait's body path. ``docs`` writes ``DOCS/gaits.md`` (system, gait, class, claimed motion,
predicted net motion per cycle, verdict, source) and the figures under ``DOCS/figures/``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gait_mechanics.cli.gait_common import guarded
from gait_mechanics.errors import GaitError

__all__ = ['gaits_table', 'generate_docs', 'generate_figures', 'register']


def _systems(only: list[str] | None) -> list[str]:
    from gait_mechanics.catalog import SYSTEM_IDS
    if not only:
        return list(SYSTEM_IDS)
    bad = [s for s in only if s not in SYSTEM_IDS]
    if bad:
        raise GaitError(f'unknown system {bad[0]!r}; known: {", ".join(SYSTEM_IDS)}.')
    return list(only)


def _model(system_id: str, spec: Any = None) -> Any:
    from gait_mechanics.model import load_model
    parameter_set = getattr(spec, 'parameter_set', None) if spec is not None else None
    return load_model(system_id, None, parameter_set)


def generate_figures(out: Path, systems: list[str] | None = None, *,
                     paths: bool = True) -> list[Path]:
    """
    Write the figures of every library gait of ``systems`` into ``out``.

    :returns: the written files.
    """
    from gait_mechanics import plotting
    from gait_mechanics.gaits import library_gaits
    from gait_mechanics.simulate import simulate

    written: list[Path] = []
    for sid in _systems(systems):
        specs = library_gaits(sid)
        for spec in specs:
            model = _model(sid, spec)
            stem = f'{sid}_{spec.name}'
            written.append(plotting.plot_functions(model, [spec.gait], out / f'{stem}_height.png',
                                                   what='height',
                                                   title=f'{sid} {spec.name}'))
            if model.has_momentum and model.gamma(model_base_point(model)) is not None:
                written.append(plotting.plot_functions(model, [spec.gait],
                                                       out / f'{stem}_gamma.png', what='gamma',
                                                       title=f'{sid} {spec.name}'))
            if paths:
                try:
                    result = simulate(model, spec.gait, cycles=1)
                except GaitError:
                    continue
                written.append(plotting.plot_path(model, result, out / f'{stem}_path.png'))
    return written


def model_base_point(model: Any) -> Any:
    """Return a small base-space sample (m, 1) for probing optional evaluators."""
    import numpy as np
    return np.full((int(model.m), 1), 0.1)


def _fmt(values: Any, names: Any) -> str:
    return ', '.join(f'{n} {float(v):+.4g}' for n, v in zip(names, values, strict=True))


def gaits_table(systems: list[str] | None = None) -> tuple[str, list[dict[str, Any]]]:
    """
    Return the Markdown table of the library and one record per gait.

    Each record: system, gait, class, claim, net (one cycle), verdict, source.
    """
    from gait_mechanics.gaits import claim_verdict, library_gaits
    from gait_mechanics.simulate import simulate

    rows = ['| system | gait | class | claimed motion | predicted net motion per cycle | '
            'claim | source |',
            '|---|---|---|---|---|---|---|']
    records: list[dict[str, Any]] = []
    for sid in _systems(systems):
        for spec in library_gaits(sid):
            model = _model(sid, spec)
            claim = spec.claim
            sign = {1: '+', -1: '-', 0: ''}[claim.sign]
            claimed = f'{sign}{claim.direction}'
            if claim.zero:
                claimed += f' only ({claim.measure})'
            try:
                res = simulate(model, spec.gait, cycles=1)
            except GaitError as exc:
                rows.append(f'| {sid} | {spec.name} | - | {claimed} | rejected: {exc} | - | '
                            f'{spec.source} |')
                continue
            ok, detail = claim_verdict(spec, res)
            verdict = 'holds' if ok else 'does not hold'
            if spec.expected != 'holds':
                verdict += f' ({spec.expected})'
            name = spec.name + (' (reconstruction)' if spec.reconstruction else '')
            rows.append(f'| {sid} | {name} | {res.gait_type} | {claimed} | '
                        f'{_fmt(res.net, res.fiber_coordinates)} | {verdict} | '
                        f'{spec.source} |')
            records.append({'system': sid, 'gait': spec.name, 'class': res.gait_type,
                            'claim': claimed, 'net': res.net.tolist(), 'holds': ok,
                            'detail': detail, 'expected': spec.expected,
                            'reconstruction': spec.reconstruction, 'source': spec.source})
    return '\n'.join(rows) + '\n', records


def generate_docs(root: Path, systems: list[str] | None = None, *,
                  figures: bool = True) -> Path:
    """Write ``root/gaits.md`` and (optionally) the figures under ``root/figures``."""
    table, records = gaits_table(systems)
    lines = [
        '# The gait library',
        '',
        'Generated by `gaitplan docs --out docs` from `gait_mechanics.gaits.library` (do not '
        'edit by hand). Every gait of the dissertation, per system, with the thesis\' claim, '
        'the class found by `gait_mechanics.evaluation.classify` and the net group motion '
        'after one cycle from the identity at rest (reduced route; the full '
        'Lagrange-d\'Alembert route agrees to 1e-8). Signs follow errata item 1: '
        'I_GEO = -(winding-weighted area integral of F).',
        '',
        table,
        '',
        '## Details',
        '',
    ]
    for rec in records:
        lines.append(f'- **{rec["system"]} {rec["gait"]}**: {rec["detail"]}')
    if figures:
        out = root / 'figures'
        written = generate_figures(out, systems)
        lines += ['', '## Figures', '']
        for path in written:
            lines.append(f'- [{path.name}](figures/{path.name})')
    target = root / 'gaits.md'
    try:
        root.mkdir(parents=True, exist_ok=True)
        target.write_text('\n'.join(lines) + '\n')
    except OSError as err:
        raise GaitError(f'cannot write {str(target)!r}: '
                        f'{err.strerror or type(err).__name__}.') from err
    return target


@guarded
def _figures(args: argparse.Namespace) -> int:
    written = generate_figures(Path(args.out), args.system, paths=not args.no_paths)
    print(f'{len(written)} figures in {args.out}')
    return 0


@guarded
def _docs(args: argparse.Namespace) -> int:
    target = generate_docs(Path(args.out), args.system, figures=not args.no_figures)
    print(target)
    return 0


def register(subparsers: Any) -> None:
    """Add the ``figures`` and ``docs`` verbs."""
    parser = subparsers.add_parser('figures', help='draw every library figure',
                                   description=__doc__)
    parser.add_argument('--out', required=True, metavar='DIR')
    parser.add_argument('--system', action='append', metavar='SYSTEM',
                        help='only this system (repeatable)')
    parser.add_argument('--no-paths', action='store_true', help='skip the body-path figures')
    parser.set_defaults(func=_figures)
    docs = subparsers.add_parser('docs', help='write docs/gaits.md and its figures',
                                 description=__doc__)
    docs.add_argument('--out', default='docs', metavar='DIR')
    docs.add_argument('--system', action='append', metavar='SYSTEM')
    docs.add_argument('--no-figures', action='store_true')
    docs.set_defaults(func=_docs)
