"""
Section 9.7: how the motion per cycle depends on the timing of a gait (issue 13).

Law checked: from rest, the reduced equations are invariant under a uniform change of period
(rho_dot = r_dot^T Sigma r_dot + (c . r_dot) rho is homogeneous of degree one in the rate of
the phase once rho is divided by that rate, so rho scales with 1/T and its contribution per
cycle does not), for every gait class; a non-uniform timing s = t + 0.5 sin t leaves a
kinematic gait's net motion unchanged (A r_dot dt = A dr) but changes a purely dynamic or
kinodynamic one (the momentum built up depends on how fast each part of the cycle is swept).
"""

from __future__ import annotations

import numpy as np
import pytest

from gait_mechanics.gaits import expression_gait, get_spec
from gait_mechanics.model import load_model
from gait_mechanics.optimize import expressions
from gait_mechanics.sensitivity import FourierLayout
from gait_mechanics.simulate import simulate


def _gaits(sid: str, name: str) -> tuple[object, list[object]]:
    spec = get_spec(sid, name)
    model = load_model(sid, parameter_set=spec.parameter_set)
    layout = FourierLayout(model.m, 6)
    s = np.linspace(0.0, 2 * np.pi, 256, endpoint=False)
    texts = expressions(layout, layout.project(spec.gait.r(s / spec.gait.omega)))
    out = []
    for warp in ('t', '(t + 0.5*sin(t))'):
        out.append(expression_gait(sid, [e.replace('*t)', f'*{warp})') for e in texts],
                                   parameter_set=spec.parameter_set))
    return model, out


@pytest.mark.parametrize(('sid', 'name', 'kinematic'), [
    ('kinematic_snake', 'phi1', True), ('snakeboard', 'PD_phi1', False),
    ('vi_snakeboard', 'KD_phi1', False)])
def test_period_and_timing(sid: str, name: str, kinematic: bool) -> None:
    model, (uniform, warped) = _gaits(sid, name)
    nets = [simulate(model, uniform.with_(period=T), cycles=2).net
            for T in (np.pi, 2 * np.pi, 4 * np.pi)]
    for net in nets[1:]:
        assert np.allclose(net, nets[0], atol=1e-7)
    change = np.max(np.abs(simulate(model, warped).net - simulate(model, uniform).net))
    if kinematic:
        assert change < 1e-7
    else:
        assert change > 0.05 * np.max(np.abs(nets[0]))
