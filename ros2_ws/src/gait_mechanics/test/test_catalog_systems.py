"""
Catalog systems against the errata's default-parameter table and the thesis' gaits.

The defaults are typed from the table "Default parameters of the catalog" of
docs/errata.md; the gaits come from the gait library (typed from the thesis'
tables), which must fit inside each system's mechanical joint limits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gait_mechanics.catalog import get_description

#: errata.md, "Default parameters of the catalog" (the seven systems of this catalog).
ERRATA_DEFAULTS = {
    'rr_pivot': {'m': 1.0, 'L': 1.0, 'R': 1.0},
    'pivoting_snake': {'m': 1.0, 'L': 1.0, 'R': 1.0},
    'kinematic_snake': {'L': 1.0, 'R': 1.0},
    'trikke': {'M_L': 1 / 3, 'J_L': 3.0, 'L': 2.0, 'M_R': 1.0, 'J_R': 1.0, 'R': 1.0},
    'snakeboard': {'M': 1.0, 'L': 1.0, 'J_r': 0.5, 'J_w': 0.125, 'J': 0.25},
    'vi_snakeboard': {'m': 1.0, 'L': 1.0, 'R': 1.0, 'j': 1.0, 'm_c': 0.0, 'j_c': 0.0},
    'four_link_snake': {'m': 1.0, 'l': 1.0},
}


@pytest.mark.parametrize('system_id', sorted(ERRATA_DEFAULTS))
def test_defaults_follow_the_errata_table(system_id: str) -> None:
    """Each system's defaults are those of errata.md's table (plus irrelevant extras)."""
    defaults = get_description(system_id).default_parameters()
    for name, value in ERRATA_DEFAULTS[system_id].items():
        assert defaults[name] == pytest.approx(value, rel=1e-15), name


def test_snakeboard_inertia_assumption() -> None:
    """Section 7.4.1 assumes J + J_r + 2 J_w = M L^2; the defaults satisfy it."""
    p = get_description('snakeboard').default_parameters()
    assert p['J'] + p['J_r'] + 2 * p['J_w'] == pytest.approx(p['M'] * p['L'] ** 2)


def test_vi_snakeboard_ch8_robot() -> None:
    """Errata 22: the Ch. 8 robot has R = 2L, j = m R^2 and a middle link with mass."""
    p = get_description('vi_snakeboard').resolve_parameters(parameter_set='ch8_robot')
    assert p['R'] == pytest.approx(2 * p['L'])
    assert p['j'] == pytest.approx(p['m'] * p['R'] ** 2)
    assert 0 < p['m_c'] < 2 * p['m'] and p['j_c'] > 0


@pytest.mark.parametrize('system_id', sorted(ERRATA_DEFAULTS))
def test_thesis_gaits_fit_the_joint_limits(system_id: str) -> None:
    """Every library gait typed from the thesis' tables stays inside the joint limits."""
    from gait_mechanics.gaits import library_gaits

    limits = np.array(get_description(system_id).joint_limits)
    assert np.all(np.isfinite(limits))
    assert np.all(limits[:, 1] - limits[:, 0] <= 4 * math.pi)
    specs = [spec for spec in library_gaits(system_id) if not spec.reconstruction]
    if system_id != 'four_link_snake':  # Table 9.1 is empty (erratum 11)
        assert specs, f'no thesis gaits for {system_id}'
    for spec in specs:
        gait = spec.gait
        t = np.linspace(0.0, gait.period, 201)
        r = np.stack([gait.state(float(x))[0] for x in t], axis=1)
        assert np.all(r >= limits[:, :1] - 1e-12), (spec.name, r.min(axis=1))
        assert np.all(r <= limits[:, 1:] + 1e-12), (spec.name, r.max(axis=1))
