"""
Generated N-link chains (``gaitplan new chain``) against the built-in systems they generalise.

The chain convention (alpha_i = theta_{i+1} - theta_i, links tail to head) differs from the
thesis' three-link snakes, whose alpha1 is the rear link's angle relative to the middle one:
alpha1_thesis = -alpha1_chain, alpha2_thesis = alpha2_chain (alpha3 of the four-link snake is
link 4 relative to link 3 in both).  Hence A_chain(a) = A_thesis(P a) P with P = diag(-1, 1,
...), and F_chain = det(P) F_thesis(P a) for the (1, 2) pair (the sign of each pair's F is
the product of the two signs).
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from gait_mechanics.chains import chain_text
from gait_mechanics.cli import main
from gait_mechanics.description_file import description_from_data, load_description_file
from gait_mechanics.errors import ModelError
from gait_mechanics.model import compile_description, load_model
from gait_mechanics.safe_yaml import parse_located


def _desc(text: str, tmp_path: Path | None = None):
    data, located = parse_located(text, 'chain.yaml')
    return description_from_data(data, located)


def _shapes(m: int, n: int = 50, seed: int = 4) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-2.5, 2.5, (m, n))


def _compare(chain, builtin, m: int) -> None:
    P = np.diag([-1.0] + [1.0] * (m - 1))
    r = _shapes(m)
    ok = (np.abs(builtin.singular_value(P @ r)) > 1e-3)
    r = r[:, ok]
    rb = P @ r
    A_chain = chain.A(r)
    A_thesis = np.einsum('ij...,jk->ik...', builtin.A(rb), P)
    assert np.max(np.abs(A_chain - A_thesis) / np.maximum(1, np.abs(A_thesis))) < 1e-12
    signs = np.array([P[j, j] * P[k, k] for j, k in itertools.combinations(range(m), 2)])
    F_chain = chain.height(r)
    F_thesis = builtin.height(rb)
    if m == 2:
        F_thesis = F_thesis * signs[0]
    else:
        F_thesis = F_thesis * signs[None, :, None]
    assert np.max(np.abs(F_chain - F_thesis) / np.maximum(1, np.abs(F_thesis))) < 1e-12


def test_viscous_three_link_chain_is_purcells_swimmer():
    chain = compile_description(_desc(chain_text(3, 'viscous')))
    builtin = load_model('purcell_swimmer')
    r = _shapes(2)
    assert np.max(np.abs(chain.A(r) - builtin.A(r))) < 1e-12
    assert np.max(np.abs(chain.height(r) - builtin.height(r))) < 1e-12
    assert np.max(np.abs(chain.metric(r) - builtin.metric(r))) < 1e-12


def test_wheeled_three_link_chain_is_the_kinematic_snake():
    """Links of length 2 (L = R = 1), wheel sets at the link centres."""
    chain = compile_description(_desc(chain_text(3, 'wheeled', lengths=(2, 2, 2))))
    assert chain.system_type == 'principally_kinematic' and chain.k == 3
    _compare(chain, load_model('kinematic_snake'), 2)


@pytest.mark.parametrize(('n', 'sid'), [(3, 'floating_snake'), (4, 'four_link_snake')])
def test_floating_chain_is_the_floating_snake(n, sid):
    """COM frame along the middle link; the thesis' links have inertia m l^2 = m (2l)^2/4."""
    text = chain_text(n, 'floating', lengths=[2.0] * n, frame='centre-of-mass')
    text = text.replace('^2/12', '^2/4')
    chain = compile_description(_desc(text), route='numeric')
    _compare(chain, load_model(sid), n - 1)


@pytest.mark.parametrize('kind', ['floating', 'wheeled'])
def test_symbolic_and_numeric_routes_agree(kind):
    desc = _desc(chain_text(3, kind, lengths=(0.7, 1.1, 0.9), masses=(1.0, 2.0, 0.5)))
    sym = compile_description(desc, route='symbolic')
    num = compile_description(desc, route='numeric')
    r = _shapes(2)
    ok = np.abs(sym.singular_value(r)) > 1e-3
    r = r[:, ok]
    for name in ('A', 'height', 'mass_matrix', 'singular_value'):
        a, b = getattr(sym, name)(r), getattr(num, name)(r)
        assert np.max(np.abs(a - b) / np.maximum(1, np.abs(b))) < 1e-12, name


@pytest.mark.parametrize('frame', ['middle', 'centre-of-mass', 'head', 'tail'])
def test_frames_differ_by_a_fixed_body_transformation(frame):
    """A viscous chain's motion does not depend on the frame (xi of the head link agrees)."""
    n = 3
    ref = compile_description(_desc(chain_text(n, 'viscous', frame='head')))
    other = compile_description(_desc(chain_text(n, 'viscous', frame=frame)))
    desc = _desc(chain_text(n, 'viscous', frame=frame))
    head = desc.drag[-1]
    import sympy as sp

    r = _shapes(n - 1, 10)
    values = {p.symbol: p.default for p in desc.parameters}
    exprs = (head.position[0], head.position[1], head.orientation)
    fn = sp.lambdify(desc.base, [e.xreplace(values) for e in exprs]
                     + [sp.diff(e, a).xreplace(values) for e in exprs for a in desc.base],
                     'numpy')
    for i in range(r.shape[1]):
        vals = np.array([np.broadcast_to(v, ()) for v in fn(*r[:, i])], dtype=float)
        px, py, ph = vals[:3]
        J = vals[3:].reshape(3, n - 1)
        rdot = np.random.default_rng(i).normal(size=n - 1)
        xi = -other.A(r[:, i]) @ rdot  # the frame's body velocity
        # velocity of the head link's frame, in the head link's own axes
        v = np.array([xi[0] - xi[2] * py, xi[1] + xi[2] * px]) + J[:2] @ rdot
        w = xi[2] + J[2] @ rdot
        c, s = np.cos(ph), np.sin(ph)
        head_xi = np.array([c * v[0] + s * v[1], -s * v[0] + c * v[1], w])
        assert np.allclose(head_xi, -ref.A(r[:, i]) @ rdot, atol=1e-12)


def test_too_many_wheel_sets_are_refused(tmp_path, capsys):
    with pytest.raises(ModelError, match='at most 3 wheel sets'):
        chain_text(5, 'wheeled', wheels=(1, 2, 3, 5))
    out = tmp_path / 'w.yaml'
    code = main(['new', 'chain', '--links', '5', '--kind', 'wheeled', '--wheels', '1,2,3,4,5',
                 '--out', str(out)])
    err = capsys.readouterr().err
    assert code == 2 and 'constrain the shape itself' in err and 'at most 3' in err
    assert not out.exists()


def test_new_chain_writes_a_valid_file(tmp_path, capsys):
    out = tmp_path / 'snake5.yaml'
    code = main(['new', 'chain', '--links', '5', '--kind', 'wheeled', '--wheels', '1,3,5',
                 '--lengths', '1,1,1,1,1', '--id', 'snake5', '--out', str(out)])
    assert code == 0, capsys.readouterr().err
    desc = load_description_file(out)
    assert desc.id == 'snake5' and len(desc.wheels) == 3 and len(desc.base) == 4
    assert main(['new', 'chain', '--links', '5', '--kind', 'wheeled', '--out', str(out)]) == 2
    model = compile_description(desc)  # m = 4: numeric route
    assert model.meta['route'] == 'numeric' and model.system_type == 'principally_kinematic'
    assert model.height(np.array([0.3, -0.2, 0.5, 0.1])).shape == (3, 6)
