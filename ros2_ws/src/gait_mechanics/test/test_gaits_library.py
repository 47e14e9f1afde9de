"""
The gait library: every entry is well formed and every thesis claim holds.

A claim that does not hold must be documented: the entry's ``expected`` names the erratum of
docs/errata.md (or the finding) that explains it, and the test checks that the gait indeed
behaves the way the erratum says (each cited erratum has its behaviour check here).
"""

from __future__ import annotations

from collections.abc import Callable
import math
import re
from typing import Any

import numpy as np
import pytest

from gait_mechanics.catalog import get_description, SYSTEM_IDS
from gait_mechanics.errors import GaitError
from gait_mechanics.gaits import claim_verdict, get_gait, get_spec, library_gaits
from gait_mechanics.simulate import simulate

LIBRARY = [(sid, spec.name) for sid in SYSTEM_IDS for spec in library_gaits(sid)]


def _erratum_7(result: Any) -> bool:
    """Erratum 7: the printed Table 7.4 phi2/phi3 rotate about x only (body frame)."""
    zeta = result.zeta
    return bool(abs(zeta[0]) > 0.1 and np.max(np.abs(zeta[1:])) < 1e-9)


def _erratum_19(result: Any) -> bool:
    """Erratum 19: the printed KD phi3 moves along y only and does not rotate."""
    zeta = result.zeta
    return bool(abs(zeta[1]) > 0.1 and abs(zeta[0]) < 1e-9 and abs(zeta[2]) < 1e-9)


#: The behaviour each erratum (docs/errata.md) cited by a documented failure predicts.
ERRATUM_BEHAVIOUR: dict[str, Callable[[Any], bool]] = {'7': _erratum_7, '19': _erratum_19}


def test_every_system_has_gaits_with_unique_names() -> None:
    for sid in SYSTEM_IDS:
        specs = library_gaits(sid)
        assert specs, sid
        names = [s.name for s in specs]
        assert len(names) == len(set(names))
        base = len(get_description(sid).base)
        for spec in specs:
            assert spec.gait.base_dim == base
            assert spec.gait.closure_gap() < 1e-9
            assert spec.source and spec.description and spec.claim.text
            assert spec.claim.direction in {'x', 'y', 'theta', 'alpha', 'beta', 'gamma'}


def test_unknown_names_list_what_exists() -> None:
    with pytest.raises(GaitError, match='known: phi1, phi2, square'):
        get_gait('floating_snake', 'phi9')
    with pytest.raises(GaitError, match='unknown system'):
        library_gaits('hovercraft')


def test_pivoting_snake_time_law_is_smooth_and_path_identical() -> None:
    """Erratum 8: the smooth time law traces the printed fifth-root superellipse."""
    gait = get_gait('pivoting_snake', 'phi1')
    t = np.linspace(0.0, 2 * math.pi, 2001)
    r = gait.r(t)
    u = (2 * r / math.pi - 1.0)  # (sin t^(1/5), cos t^(1/5)) up to the time law
    np.testing.assert_allclose(np.abs(u[0]) ** 10 + np.abs(u[1]) ** 10, 1.0, atol=1e-12)
    assert np.max(np.abs(gait.r_dot(t))) < 10.0
    assert np.all(r >= -1e-12) and np.all(r <= math.pi + 1e-12)


@pytest.fixture(scope='module')
def one_cycle(model_of: Callable[..., Any]) -> dict[tuple[str, str], Any]:
    out = {}
    for sid, name in LIBRARY:
        spec = get_spec(sid, name)
        out[(sid, name)] = simulate(model_of(sid, None, spec.parameter_set), spec.gait)
    return out


@pytest.mark.parametrize(('sid', 'name'), LIBRARY)
def test_thesis_claim(one_cycle: dict[tuple[str, str], Any], sid: str, name: str) -> None:
    spec = get_spec(sid, name)
    result = one_cycle[(sid, name)]
    holds, detail = claim_verdict(spec, result)
    if spec.expected == 'holds':
        assert holds, f'{sid} {name}: {detail}'
        return
    # A documented failure: it fails, and behaves as each erratum it cites predicts.
    assert not holds, f'{sid} {name} was expected to fail ({spec.expected}) but {detail}'
    for item in re.findall(r'erratum (\d+)', spec.expected):
        assert item in ERRATUM_BEHAVIOUR, f'{sid} {name}: no behaviour check of erratum {item}'
        assert ERRATUM_BEHAVIOUR[item](result), f'{sid} {name}: not as erratum {item} says'


def test_each_erratum_check_covers_a_library_gait() -> None:
    cited = {item for sid, name in LIBRARY
             for item in re.findall(r'erratum (\d+)', get_spec(sid, name).expected)}
    assert cited == set(ERRATUM_BEHAVIOUR)


def test_floating_snake_gaits_rotate_clockwise(
        one_cycle: dict[tuple[str, str], Any]) -> None:
    for name in ('phi1', 'phi2', 'square'):
        net = one_cycle[('floating_snake', name)].net
        assert net[2] < 0 and np.max(np.abs(net[:2])) < 1e-12
