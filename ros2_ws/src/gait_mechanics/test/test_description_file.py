"""
System description files: the shipped examples reproduce the built-in systems; bad files.

The examples (``gait_mechanics/examples/*.yaml``) are compared with the catalog modules in
three independent ways: the sympy expressions they produce (srepr fingerprint) and every
non-derived field; the connection and height functions of the file compiled by the numeric
route (a linear solve per shape, :mod:`gait_mechanics.numeric_route`) against the built-in
model compiled symbolically, at 50 random shapes; and, for the mixed systems (momentum), the
file's own symbolic derivation (a separate cache entry) for A, Gamma_bar Sigma and F.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from gait_mechanics.catalog import get_description, SYSTEM_IDS
from gait_mechanics.cli import main
from gait_mechanics.description_file import DescriptionFileError, load_description_file
from gait_mechanics.model import compile_description, load_model
from gait_mechanics.registry import list_systems, load_system, resolve_system

EXAMPLES = Path(__file__).resolve().parents[1] / 'gait_mechanics' / 'examples'
NUMERIC = ('floating_snake', 'rr_pivot', 'pivoting_snake', 'kinematic_snake',
           'four_link_snake', 'purcell_swimmer')
MIXED = ('trikke', 'snakeboard', 'vi_snakeboard')


def _example(sid: str):
    return load_description_file(EXAMPLES / f'{sid}.yaml')


def test_every_builtin_has_an_example():
    stems = sorted(p.stem for p in EXAMPLES.glob('*.yaml'))
    assert stems == sorted([*SYSTEM_IDS, 'viscous_chain4', 'viscous_chain5'])


@pytest.mark.parametrize('n', [4, 5])
def test_viscous_chain_examples(n):
    """The shipped 4- and 5-link swimmers: numeric route, symmetric positive metric."""
    model = load_system(str(EXAMPLES / f'viscous_chain{n}.yaml'))
    assert model.system_type == 'viscous' and model.m == n - 1
    r = np.random.default_rng(n).uniform(-1, 1, (n - 1, 20))
    M = np.moveaxis(model.metric(r), -1, 0)
    assert np.allclose(M, np.swapaxes(M, 1, 2), atol=1e-14)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    assert model.height(r).shape == (3, (n - 1) * (n - 2) // 2, 20)


@pytest.mark.parametrize('sid', SYSTEM_IDS)
def test_example_has_the_builtin_content(sid):
    """Same sympy expressions (srepr), parameters, limits, sets, scaling as the module."""
    file, builtin = _example(sid), get_description(sid)
    assert file.fingerprint() == builtin.fingerprint()
    for attr in ('id', 'title', 'section', 'group', 'base', 'parameters', 'joint_limits',
                 'parameter_sets', 'momentum_scaling'):
        a, b = getattr(file, attr), getattr(builtin, attr)
        if attr == 'joint_limits':
            assert np.allclose(a, b, rtol=1e-15, atol=0), attr
        elif attr == 'parameters':
            assert [(p.name, p.default, p.unit, p.positive) for p in a] == \
                [(p.name, p.default, p.unit, p.positive) for p in b]
        else:
            assert a == b, attr


def _shapes(model, n: int = 50) -> np.ndarray:
    rng = np.random.default_rng(20)
    lo = np.array([lim[0] for lim in model.joint_limits])
    hi = np.array([lim[1] for lim in model.joint_limits])
    r = rng.uniform(lo[:, None], hi[:, None], (model.m, 4 * n))
    ok = np.abs(model.singular_value(r)) > 1e-3
    return r[:, ok][:, :n]


def _close(a: np.ndarray, b: np.ndarray) -> float:
    """Return max |a - b| / max(1, |b|) elementwise."""
    return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))))


@pytest.mark.parametrize('sid', NUMERIC)
def test_example_numeric_route_reproduces_the_builtin_model(sid):
    builtin = load_model(sid)
    file_model = compile_description(_example(sid), route='numeric')
    assert file_model.meta['route'] == 'numeric'
    r = _shapes(builtin)
    assert r.shape[1] == 50
    assert _close(file_model.A(r), builtin.A(r)) < 1e-12
    if builtin.m >= 2:
        assert _close(file_model.height(r), builtin.height(r)) < 1e-12
    assert file_model.system_type == builtin.system_type and file_model.k == builtin.k


@pytest.mark.parametrize('sid', [pytest.param(s, marks=() if s == 'trikke'
                                              else pytest.mark.slow) for s in MIXED])
def test_example_symbolic_route_reproduces_the_builtin_mixed_model(sid):
    builtin = load_model(sid)
    file_model = compile_description(_example(sid), route='symbolic')
    r = _shapes(builtin)
    assert _close(file_model.A(r), builtin.A(r)) < 1e-12
    gs_file = np.einsum('ij...,jkl...->ikl...', file_model.Gamma_bar(r), file_model.Sigma(r))
    gs_builtin = np.einsum('ij...,jkl...->ikl...', builtin.Gamma_bar(r), builtin.Sigma(r))
    assert _close(gs_file, gs_builtin) < 1e-12
    if builtin.m >= 2:
        assert _close(file_model.height(r), builtin.height(r)) < 1e-12


# -- bad files ----------------------------------------------------------------------------
GOOD = """id: my_chain
title: Two links
group: SE(2)
base: [alpha1]
parameters:
  - {name: m, default: 1.0, unit: kg, meaning: mass}
bodies:
  - {name: a, mass: m, inertia: m/12, position: [-0.5, 0], orientation: 0}
  - {name: b, mass: m, inertia: m/12, position: [0.5*cos(alpha1), 0.5*sin(alpha1)],
     orientation: alpha1}
"""


def _write(tmp_path: Path, text: str, name: str = 'sys.yaml') -> Path:
    path = tmp_path / name
    path.write_text(text, encoding='utf-8')
    return path


def _error(tmp_path: Path, text: str) -> str:
    with pytest.raises(DescriptionFileError) as info:
        load_description_file(_write(tmp_path, text))
    message = str(info.value)
    assert '\n' not in message
    return message


def test_good_file_loads(tmp_path):
    desc = load_description_file(_write(tmp_path, GOOD))
    assert desc.id == 'my_chain' and desc.base_names == ('alpha1',)


@pytest.mark.parametrize(('old', 'new', 'expect'), [
    ('group: SE(2)', 'group: SE(3)', ['line 3', 'key group', "unknown group 'SE(3)'"]),
    ('mass: m, inertia: m/12, position: [-0.5', 'mass: m, inertia: m/12, colour: red, '
     'position: [-0.5', ['line 8', 'key bodies[0].colour', 'unknown key']),
    ('inertia: m/12, position: [-0.5', 'inertia: __import__(m), position: [-0.5',
     ['line 8', 'key bodies[0].inertia', 'bad expression']),
    ('inertia: m/12, position: [-0.5', "inertia: \"m.__class__\", position: [-0.5",
     ['line 8', 'bodies[0].inertia', 'bad expression']),
    ('position: [-0.5, 0]', 'position: [-0.5]',
     ['line 8', 'bodies[0].position', 'list of 2 expressions']),
    ('default: 1.0', 'default: -1.0', ['line 6', 'parameters[0].default', 'positive']),
    ('[alpha1]', '[t]', ['line 4', 'base[0]', 'reserved']),
    ('position: [0.5*cos(alpha1)', 'position: [0.5*cos(beta)',
     ['line 9', 'bodies[1].position', 'bad expression']),
    ('id: my_chain', 'id: My Chain', ['line 1', 'key id', 'expected an id']),
    ('mass: m, inertia: m/12, position: [-0.5', 'mass: -2*m, inertia: m/12, position: [-0.5',
     ['bodies[0].mass', 'impossible system', 'negative mass']),
])
def test_schema_errors_name_file_line_key(tmp_path, old, new, expect):
    assert old in GOOD
    message = _error(tmp_path, GOOD.replace(old, new, 1))
    assert 'sys.yaml' in message
    for part in expect:
        assert part in message, (part, message)


@pytest.mark.parametrize(('text', 'expect'), [
    ('id: a\nid: b\n', 'duplicate key'),
    ('x: &a [1]\ny: *a\n', 'anchors'),
    ('id: !!python/object:os.system x\n', 'tag'),
    ('id: [unclosed\n', 'not valid YAML'),
    ('- 1\n- 2\n', 'expected a mapping'),
])
def test_hostile_yaml_is_refused(tmp_path, text, expect):
    assert expect in _error(tmp_path, text)


def test_binary_and_huge_files_are_refused(tmp_path):
    (tmp_path / 'bin.yaml').write_bytes(b'id: x\x00\n')
    with pytest.raises(DescriptionFileError, match='NUL'):
        load_description_file(tmp_path / 'bin.yaml')
    (tmp_path / 'big.yaml').write_bytes(b'#' * (300 * 1024))
    with pytest.raises(DescriptionFileError, match='larger than'):
        load_description_file(tmp_path / 'big.yaml')


def test_wheels_that_constrain_the_shape_are_refused(tmp_path):
    """Four wheel sets on a three-link snake: more constraints than the fiber takes."""
    text = (EXAMPLES / 'kinematic_snake.yaml').read_text().replace('id: kinematic_snake',
                                                                   'id: k4')
    text = text.replace("  - {name: front, point: [front_x, front_y], direction: alpha2}",
                        "  - {name: front, point: [front_x, front_y], direction: alpha2}\n"
                        "  - {name: extra, point: [L, 0], direction: 0}")
    message = _error(tmp_path, text)
    assert 'constrain the shape itself' in message and 'at most 3' in message


# -- discovery ----------------------------------------------------------------------------
def test_system_path_and_builtin_ids(tmp_path, monkeypatch):
    _write(tmp_path, GOOD, 'chain.yaml')
    _write(tmp_path, GOOD.replace('id: my_chain', 'id: floating_snake'), 'shadow.yaml')
    monkeypatch.setenv('GAIT_SYSTEM_PATH', str(tmp_path))
    errors: list[str] = []
    sources = list_systems(errors=errors)
    assert [s.id for s in sources[:len(SYSTEM_IDS)]] == list(SYSTEM_IDS)
    user = [s for s in sources if not s.builtin]
    assert [(s.id, s.path) for s in user] == [('my_chain', tmp_path / 'chain.yaml')]
    assert len(errors) == 1 and 'built-in system' in errors[0] and 'shadow.yaml' in errors[0]
    assert resolve_system('my_chain').path == tmp_path / 'chain.yaml'
    assert resolve_system('floating_snake').builtin
    with pytest.raises(Exception, match='built-in system'):
        resolve_system(str(tmp_path / 'shadow.yaml'))
    model = load_system(str(tmp_path / 'chain.yaml'))
    assert model.system_type == 'purely_mechanical' and model.m == 1


@dataclass
class _Out:
    returncode: int
    stdout: str
    stderr: str


@pytest.fixture
def gaitplan(capsys, monkeypatch):
    def run(*args: str, env: dict | None = None) -> _Out:
        for k, v in (env or {}).items():
            monkeypatch.setenv(k, v)
        capsys.readouterr()
        code = main(list(args))
        out = capsys.readouterr()
        for k in env or {}:
            monkeypatch.delenv(k)
        return _Out(code, out.out, out.err)
    return run


def test_cli_derive_systems_inspect(tmp_path, gaitplan):
    _gaitplan = gaitplan
    path = _write(tmp_path, GOOD, 'chain.yaml')
    out = _gaitplan('derive', str(path), '--json')
    assert out.returncode == 0, out.stderr
    assert '"type": "purely_mechanical"' in out.stdout
    bad = _write(tmp_path, GOOD.replace('group: SE(2)', 'group: SE(5)'), 'bad.yaml')
    out = _gaitplan('derive', str(bad))
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1
    assert 'bad.yaml: line 3: key group' in out.stderr
    metric = _gaitplan('inspect', str(EXAMPLES / 'purcell_swimmer.yaml'), '--at', '0.3,-0.5',
                       '--metric')
    # the example reuses the built-in id: refused as a user file
    assert metric.returncode == 2 and 'built-in system' in metric.stderr
    metric = _gaitplan('inspect', 'purcell_swimmer', '--at', '0.3,-0.5', '--metric', '--json')
    assert metric.returncode == 0, metric.stderr
    import json

    rec = json.loads(metric.stdout)
    M = np.asarray(rec['metric'])
    assert M.shape == (2, 2) and np.allclose(M, M.T) and np.all(np.linalg.eigvalsh(M) > 0)


@pytest.mark.slow  # lists (and so derives, on a cold cache) every built-in system
def test_cli_systems_lists_files_with_their_origin(tmp_path, gaitplan):
    path = _write(tmp_path, GOOD, 'chain.yaml')
    listing = gaitplan('systems', env={'GAIT_SYSTEM_PATH': str(tmp_path)})
    assert listing.returncode == 0, listing.stderr
    assert 'my_chain' in listing.stdout and str(path) in listing.stdout
    _write(tmp_path, GOOD.replace('id: my_chain', 'id: trikke'), 'shadow.yaml')
    listing = gaitplan('systems', env={'GAIT_SYSTEM_PATH': str(tmp_path)})
    assert listing.returncode == 2 and 'my_chain' in listing.stdout
    assert 'shadow.yaml' in listing.stderr and 'built-in system' in listing.stderr
