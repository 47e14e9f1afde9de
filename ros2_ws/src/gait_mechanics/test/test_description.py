"""System descriptions and the catalog registry: validation with named messages."""

from __future__ import annotations

import dataclasses

import pytest
import sympy as sp

from gait_mechanics.catalog import SYSTEM_IDS, get_description, module_path
from gait_mechanics.description import Body, Parameter, SystemDescription, Wheel, symbol
from gait_mechanics.errors import ModelError

a1, a2, m = symbol('alpha1'), symbol('alpha2'), symbol('m')


def _desc(**kw) -> SystemDescription:
    base = {'id': 'toy', 'title': 'toy', 'section': '0', 'group': 'SE(2)', 'base': (a1, a2),
            'parameters': (Parameter('m', 1.0),),
            'bodies': (Body('b', m, m, (sp.cos(a1), sp.sin(a2)), a1),)}
    base.update(kw)
    return SystemDescription(**base)


def test_symbols_are_canonical() -> None:
    assert symbol('alpha1') == sp.Symbol('alpha1', real=True)
    assert symbol('alpha1') is symbol('alpha1') or symbol('alpha1') == symbol('alpha1')
    with pytest.raises(ModelError, match='identifier'):
        symbol('not a name')


def test_valid_description_and_parameters() -> None:
    d = _desc(parameter_sets={'heavy': {'m': 5.0}})
    assert d.base_names == ('alpha1', 'alpha2')
    assert d.resolve_parameters() == {'m': 1.0}
    assert d.resolve_parameters(parameter_set='heavy') == {'m': 5.0}
    assert d.resolve_parameters({'m': 2}, parameter_set='heavy') == {'m': 2.0}


@pytest.mark.parametrize(('kwargs', 'pattern'), [
    ({'group': 'SE(3)'}, 'group must be one of'),
    ({'base': ()}, 'at least one variable'),
    ({'base': (sp.Symbol('alpha1'), a2)}, 'description.symbol'),
    ({'bodies': ()}, 'at least one body'),
    ({'bodies': (Body('b', m, m, (symbol('q'), 0), 0),)}, r"undeclared symbols \['q'\]"),
    ({'group': 'SO(3)'}, 'body b must be spatial'),
    ({'wheels': (Wheel('w', (0, 0), 0),), 'group': 'SO(3)',
      'bodies': (Body('b', m, sp.eye(3), (0, 0, 1), sp.eye(3)),)}, 'wheels need a planar'),
    ({'joint_limits': ((1.0, 0.0), (0.0, 1.0))}, 'joint_limits'),
    ({'parameter_sets': {'bad': {'m': -1.0}}}, 'parameter m must be positive, got -1.0'),
    ({'parameter_sets': {'bad': {'zz': 1.0}}}, "unknown parameter 'zz'"),
])
def test_invalid_descriptions(kwargs, pattern) -> None:
    with pytest.raises(ModelError, match=pattern):
        _desc(**kwargs)


def test_records_reject_strings_and_bad_defaults() -> None:
    with pytest.raises(ModelError, match='string'):
        Body('b', 'm', 1, (0, 0), 0)
    with pytest.raises(ModelError, match='positive'):
        Parameter('m', 0.0)
    with pytest.raises(ModelError, match='finite'):
        Parameter('m', float('nan'))
    with pytest.raises(ModelError, match='2 components'):
        Wheel('w', (0, 0, 0), 0)
    with pytest.raises(ModelError, match='3x3'):
        Body('b', 1, sp.eye(2), (0, 0, 1), sp.eye(3))


def test_resolve_parameters_errors() -> None:
    d = _desc()
    with pytest.raises(ModelError, match="unknown parameter 'x' for toy; known: m"):
        d.resolve_parameters({'x': 1.0})
    with pytest.raises(ModelError, match='must be a number'):
        d.resolve_parameters({'m': 'heavy'})
    with pytest.raises(ModelError, match='finite'):
        d.resolve_parameters({'m': float('inf')})
    with pytest.raises(ModelError, match="parameter_set 'x'"):
        d.resolve_parameters(parameter_set='x')


def test_fingerprint_depends_on_content_only() -> None:
    d = _desc()
    assert d.fingerprint() == _desc().fingerprint()
    assert dataclasses.replace(d, momentum_scaling=(0, 0, 1)).fingerprint() != d.fingerprint()
    moved = _desc(bodies=(Body('b', m, m, (sp.cos(a1), 2 * sp.sin(a2)), a1),))
    assert moved.fingerprint() != d.fingerprint()


def test_catalog_registry() -> None:
    assert SYSTEM_IDS[0] == 'floating_snake' and len(SYSTEM_IDS) == 9
    with pytest.raises(ModelError, match="unknown system 'x'; known systems: floating_snake"):
        get_description('x')
    with pytest.raises(ModelError, match='four_link_snake'):
        module_path('x')
    d = get_description('floating_snake')
    assert d.section == '7.1.1' and d.group == 'SE(2)' and d.base_names == ('alpha1', 'alpha2')
    assert d.default_parameters() == {'m': 1.0, 'l': 1.0}  # errata.md defaults
