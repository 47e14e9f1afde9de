"""Compiled models: grid == pointwise, output shapes, singular handling, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from gait_mechanics.catalog import SYSTEM_IDS, available_system_ids
from gait_mechanics.errors import ModelError
from gait_mechanics.model import load_model

PRESENT = set(available_system_ids())


def _need(system_id: str) -> None:
    if system_id not in PRESENT:
        pytest.skip(f'catalog module gait_mechanics/catalog/{system_id}.py not present yet')


def _grid(m: int, n: int = 5) -> np.ndarray:
    axes = [np.linspace(-2.9 + 0.37 * i, 2.7 - 0.21 * i, n + i) for i in range(m)]
    return np.stack(np.meshgrid(*axes, indexing='ij'))


@pytest.mark.parametrize('system_id', SYSTEM_IDS)
def test_grid_equals_pointwise(system_id, model_of) -> None:
    _need(system_id)
    model = model_of(system_id)
    grid = _grid(model.m, 5 if model.m < 3 else 2)
    shape = grid.shape[1:]
    evaluators = ['A', 'height', 'Gamma_bar', 'Sigma', 'integrating_factor', 'gamma']
    for name in evaluators:
        fn = getattr(model, name)
        full = fn(grid, on_singular='nan')
        if full is None:
            continue
        assert full.shape[-len(shape):] == shape
        for idx in np.ndindex(*shape):
            r = grid[(slice(None), *idx)]
            if model.is_singular(r):
                assert np.all(np.isnan(full[(..., *idx)]))
                continue
            point = fn(r)
            np.testing.assert_allclose(full[(..., *idx)], point, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize('system_id', SYSTEM_IDS)
def test_output_shapes_follow_the_contract(system_id, model_of) -> None:
    _need(system_id)
    model = model_of(system_id)
    lfib, m, k = model.l, model.m, model.k
    grid = _grid(m, 3)
    shape = grid.shape[1:]
    assert model.A(grid, on_singular='nan').shape == (lfib, m, *shape)
    assert model.singular_value(grid).shape == shape
    assert model.is_singular(grid).dtype == bool
    height = model.height(grid, on_singular='nan')
    if m == 1:
        assert height is None
    elif m == 2:
        assert height.shape == (lfib, *shape)
    else:
        assert height.shape == (lfib, m * (m - 1) // 2, *shape)
    if model.has_momentum:
        assert model.Gamma_bar(grid, on_singular='nan').shape == (lfib, lfib - k, *shape)
        assert model.Sigma(grid, on_singular='nan').shape == (lfib - k, m, m, *shape)
        assert model.integrating_factor(grid, on_singular='nan').shape == shape
        assert model.gamma(grid, on_singular='nan').shape == (lfib, *shape)
    else:
        assert model.Gamma_bar(grid) is None and model.Sigma(grid) is None
        assert model.integrating_factor(grid) is None and model.gamma(grid) is None
    assert len(model.fiber_coordinates) == lfib and len(model.base_coordinates) == m


def test_sigma_is_symmetric_and_rho_dot(model_of) -> None:
    _need('vi_snakeboard')
    model = model_of('vi_snakeboard')
    r, rd = np.array([0.4, -0.7]), np.array([0.3, 1.1])
    Sig = model.Sigma(r)[0]
    assert np.allclose(Sig, Sig.T)
    assert np.isclose(model.rho_dot(r, rd)[0], rd @ Sig @ rd)


def test_bad_input_raises_model_error(model_of) -> None:
    model = model_of('floating_snake')
    with pytest.raises(ModelError, match='2 base components'):
        model.A([0.1, 0.2, 0.3])
    with pytest.raises(ModelError, match='finite'):
        model.A([np.nan, 0.2])
    with pytest.raises(ModelError, match='on_singular'):
        model.A([0.1, 0.2], on_singular='ignore')
    with pytest.raises(ModelError, match=r"unknown system 'nope'.*floating_snake"):
        load_model('nope')
    with pytest.raises(ModelError, match=r"unknown parameter 'q'.*m, l"):
        load_model('floating_snake', {'q': 1.0})
    with pytest.raises(ModelError, match='parameter l must be positive, got -1'):
        load_model('floating_snake', {'l': -1.0})
    with pytest.raises(ModelError, match='parameter m must be positive, got 0'):
        load_model('floating_snake', {'m': 0})
    with pytest.raises(ModelError, match='finite'):
        load_model('floating_snake', {'m': float('inf')})
    with pytest.raises(ModelError, match='parameter_set'):
        load_model('floating_snake', parameter_set='ch8_robot')


def test_parameters_are_arguments_of_one_cache_entry(model_of) -> None:
    """The floating snake's A is independent of m and l (7.1.1); F3 too."""
    base = model_of('floating_snake')
    other = load_model('floating_snake', {'m': 3.0, 'l': 0.5})
    assert other.parameters == {'m': 3.0, 'l': 0.5}
    r = np.array([0.3, -1.2])
    assert np.allclose(base.A(r), other.A(r), atol=1e-15)
    assert np.allclose(base.height(r), other.height(r), atol=1e-15)
    Mt = other.mass_matrix(r)
    assert np.isclose(Mt[0, 0], 3 * 3.0)  # I_11 = 3 m (7.1.1)


def test_parameter_set(model_of) -> None:
    _need('vi_snakeboard')
    model = load_model('vi_snakeboard', parameter_set='ch8_robot')
    assert model.parameters['R'] == pytest.approx(2 * model.parameters['L'])
