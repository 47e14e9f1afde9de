"""Tests of the Section 6.2.1 symmetry rules (gait_mechanics.symmetry) against I_GEO."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from gait_mechanics.evaluation import geometric_phase_line
from gait_mechanics.gaits import ExpressionGait, get_gait
from gait_mechanics.symmetry import predict_zero_components


@pytest.mark.parametrize(('sid', 'name', 'zero'), [
    ('rr_pivot', 'phi1', {1, 2}),          # Table 7.4: rotates only about x
    ('rr_pivot', 'phi2', {0, 2}),          # erratum 7 corrected: only about y
    ('rr_pivot', 'phi3', {0, 1}),          # erratum 7 corrected: only about z
    ('kinematic_snake', 'phi3', {0, 1}),   # Table 7.6: only rotates
    ('snakeboard', 'PK_phi3', {0, 1}),
    ('vi_snakeboard', 'KD_phi3', {0, 1}),  # erratum 19 corrected
    ('vi_snakeboard', 'KD_phi3_printed', {0, 2}),  # erratum 19: printed one moves along y
])
def test_symmetry_rules_predict_the_vanishing_components(model_of: Callable[..., Any],
                                                         sid: str, name: str,
                                                         zero: set[int]) -> None:
    model = model_of(sid)
    gait = get_gait(sid, name)
    predicted, findings = predict_zero_components(model, gait)
    assert predicted == zero
    assert findings
    i_geo = geometric_phase_line(model, gait)
    scale = np.max(np.abs(i_geo))
    for i in range(3):
        if i in zero:
            assert abs(i_geo[i]) < 1e-9 * (1 + scale)
        else:
            assert abs(i_geo[i]) > 1e-6


def test_asymmetric_gait_gets_no_prediction(model_of: Callable[..., Any]) -> None:
    model = model_of('floating_snake')
    gait = ExpressionGait(expressions=('0.3 + cos(t) + 0.2*sin(2*t)', '0.5*sin(t)'))
    predicted, _ = predict_zero_components(model, gait)
    # F1 = F2 = 0 for the floating snake: only those may be predicted, never F3
    assert 2 not in predicted
