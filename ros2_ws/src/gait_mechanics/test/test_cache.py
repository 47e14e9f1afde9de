"""The on-disk model cache: hit equals cold derivation, no sympy on a warm load, keys."""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

from gait_mechanics import cache
from gait_mechanics.catalog import available_system_ids, get_description
from gait_mechanics.codegen import evaluator_exprs, RATIONAL_POWERS as POWERS
from gait_mechanics.model import clear_memory_cache, compile_description, derive, load_model


def _entries(directory: Path) -> list[Path]:
    return sorted(p for p in directory.glob('*.py') if not p.name.startswith('.'))


@pytest.mark.parametrize('system_id', ['floating_snake', 'snakeboard'])
def test_cache_hit_equals_cold_derivation(system_id, tmp_path) -> None:
    """Evaluators loaded from disk equal a direct lambdify of the symbolic derivation."""
    cold = load_model(system_id, cache_dir=tmp_path)
    assert len(_entries(tmp_path)) == 1
    clear_memory_cache()
    warm = load_model(system_id, cache_dir=tmp_path)
    assert warm._module is not cold._module  # really re-read from disk
    reduced = derive(system_id)
    syms = reduced.base + reduced.parameters
    values = list(warm.parameters.values())
    rng = np.random.default_rng(21)
    exprs = evaluator_exprs(reduced)
    for name, (flat, _dims) in exprs.items():
        fn = sp.lambdify(syms, flat, 'numpy')
        for _ in range(5):
            r = rng.uniform(0.2, 1.3, reduced.m)
            expected = np.array([complex(v).real for v in np.ravel(fn(*r, *values))])
            power = POWERS.get(name, 0)
            if power:  # rational evaluators return [den, norm2, *(num / den**power)]
                expected[2:] = expected[2:] / expected[0] ** power
            got = getattr(warm._module, name)(*r, *values).ravel()
            np.testing.assert_allclose(got, expected, rtol=1e-11, atol=1e-12)
    r = np.array([0.4, -0.3])
    np.testing.assert_array_equal(cold.A(r), warm.A(r))


def test_warm_load_does_not_import_sympy(tmp_path) -> None:
    sid = 'snakeboard' if 'snakeboard' in available_system_ids() else 'floating_snake'
    load_model(sid, cache_dir=tmp_path)
    code = ('import sys\n'
            'from gait_mechanics.model import load_model\n'
            'model = load_model(sys.argv[1], cache_dir=sys.argv[2])\n'
            'model.A([0.3, 0.4]); model.height([0.3, 0.4])\n'
            'print("sympy" in sys.modules)\n')
    out = subprocess.run([sys.executable, '-c', code, sid, str(tmp_path)], capture_output=True,
                         text=True, env=dict(os.environ), timeout=120, check=True)
    assert out.stdout.strip() == 'False', out.stderr


def test_corrupt_entry_is_rebuilt(tmp_path) -> None:
    load_model('floating_snake', cache_dir=tmp_path)
    (entry,) = _entries(tmp_path)
    entry.write_text('this is not python (\n')
    clear_memory_cache()
    model = load_model('floating_snake', cache_dir=tmp_path)
    assert np.isfinite(model.A([0.1, 0.2])).all()
    assert 'KEY = ' in entry.read_text()


def test_keys_follow_content_not_time(tmp_path) -> None:
    desc = get_description('floating_snake')
    k1 = cache.description_key(desc.fingerprint())
    assert k1 == cache.description_key(get_description('floating_snake').fingerprint())
    changed = dataclasses.replace(desc, bodies=desc.bodies[:2])
    assert cache.description_key(changed.fingerprint()) != k1
    src = Path(cache.__file__).parent / 'catalog' / 'floating_snake.py'
    key = cache.catalog_key('floating_snake', src)
    os.utime(src, None)  # touching the file does not change the key
    assert cache.catalog_key('floating_snake', src) == key
    # A user description is compiled into its own entry.
    model = compile_description(changed, cache_dir=tmp_path)
    assert model.system_id == 'floating_snake' and len(_entries(tmp_path)) == 1


def test_default_cache_dir_environment(monkeypatch, tmp_path) -> None:
    monkeypatch.setenv('GAIT_PLANNER_CACHE', str(tmp_path / 'a'))
    assert cache.default_cache_dir() == tmp_path / 'a'
    monkeypatch.delenv('GAIT_PLANNER_CACHE')
    monkeypatch.setenv('XDG_CACHE_HOME', str(tmp_path / 'xdg'))
    assert cache.default_cache_dir() == tmp_path / 'xdg' / 'gait_planner'
    monkeypatch.delenv('XDG_CACHE_HOME')
    monkeypatch.setenv('HOME', str(tmp_path / 'home'))
    assert cache.default_cache_dir() == tmp_path / 'home' / '.cache' / 'gait_planner'


def test_stale_entries_are_pruned(tmp_path) -> None:
    stale = cache.entry_path(tmp_path, 'floating_snake', 'f' * 64)
    stale.write_text('KEY = "old"\n')
    other = cache.entry_path(tmp_path, 'floating_snake_variant', 'e' * 64)
    other.write_text('KEY = "other"\n')
    load_model('floating_snake', cache_dir=tmp_path)
    names = [p.name for p in _entries(tmp_path)]
    assert stale.name not in names and other.name in names and len(names) == 2
