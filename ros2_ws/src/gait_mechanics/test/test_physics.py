"""
The MuJoCo physics twin (gait_mechanics.physics, ``gaitplan physics``).

Independent truths: the description's own expressions (evaluated with sympy, not through the
module's lambdified placements) for the generated kinematics; conservation of linear
momentum (the centre of mass of a floating snake started at rest does not move) and the
reduced prediction for the motion. Slow tests (marked) cover the library gaits and the trend
towards the no-slip limit.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest
import sympy as sp

from gait_mechanics.catalog import get_description, SYSTEM_IDS
from gait_mechanics.cli import main
from gait_mechanics.description import Body, Parameter, SystemDescription, symbol
from gait_mechanics.errors import GaitError, ModelError
from gait_mechanics.gaits import get_gait, library_gaits

mujoco = pytest.importorskip('mujoco')

from gait_mechanics import physics  # noqa: E402 (after the skip: needs mujoco at run time)


def _value(e: object, subs: dict) -> float:
    """Evaluate a description's expression (already parsed sympy) or number."""
    return float(e.subs(subs)) if isinstance(e, sp.Basic) else float(e)


def _description_pose(desc: SystemDescription, name: str, r: np.ndarray,
                      values: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """Position (3,) and rotation (3, 3) of a body or wheel, from the sympy expressions."""
    subs = {symbol(k): v for k, v in values.items()}
    subs.update({s: float(x) for s, x in zip(desc.base, r, strict=True)})
    for item in (*desc.bodies, *desc.wheels):
        if item.name != name:
            continue
        pos = item.position if isinstance(item, Body) else item.point
        p = np.array([_value(e, subs) for e in pos] + [0.0] * (3 - len(pos)))
        if desc.group == 'SO(3)':
            R = np.array(sp.Matrix(item.orientation).subs(subs), dtype=float)
        else:
            a = _value(item.orientation if isinstance(item, Body) else item.direction, subs)
            R = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0],
                          [0, 0, 1]])
        return p, R
    raise KeyError(name)


#: The catalog systems MuJoCo can build (the viscous swimmers have no resistive-force model).
BUILDABLE = tuple(s for s in SYSTEM_IDS if not get_description(s).drag)


def test_a_viscous_system_is_refused_naming_the_missing_drag_model() -> None:
    with pytest.raises(ModelError, match='purcell_swimmer: MuJoCo cannot build it: it is a '
                       'viscous'):
        physics.build_physics_model('purcell_swimmer')


@pytest.mark.parametrize('system_id', BUILDABLE)
def test_generated_kinematics_place_every_body_and_wheel_where_the_description_does(
        system_id: str) -> None:
    desc = get_description(system_id)
    values = desc.resolve_parameters()
    pm = physics.build_physics_model(system_id)
    data = mujoco.MjData(pm.model)
    rng = np.random.default_rng(3)
    for _ in range(3):
        r = rng.uniform(-1.5, 1.5, size=len(desc.base))
        physics._set_configuration(pm, data, np.eye(4), r, mujoco)
        mujoco.mj_kinematics(pm.model, data)
        height = pm.wheel_radius if pm.has_wheels else 0.0
        for body in desc.bodies:
            bid = mujoco.mj_name2id(pm.model, mujoco.mjtObj.mjOBJ_BODY, body.name)
            p, R = _description_pose(desc, body.name, r, values)
            p = p + np.array([0.0, 0.0, height])
            np.testing.assert_allclose(data.xipos[bid], p, atol=1e-9)
            np.testing.assert_allclose(data.xmat[bid].reshape(3, 3), R, atol=1e-9)
            np.testing.assert_allclose(pm.model.body_mass[bid],
                                       max(_value(body.mass, {symbol(k): v for k, v in
                                                              values.items()}),
                                           physics.EPS_MASS), rtol=1e-12)
        for wheel in desc.wheels:
            bid = mujoco.mj_name2id(pm.model, mujoco.mjtObj.mjOBJ_BODY, 'wheel_' + wheel.name)
            p, R = _description_pose(desc, wheel.name, r, values)
            np.testing.assert_allclose(data.xpos[bid][:2], p[:2], atol=1e-9)
            # the wheel's x axis is the rolling direction (its spin hinge is about y)
            np.testing.assert_allclose(data.xmat[bid].reshape(3, 3)[:, 0], R[:, 0], atol=1e-9)
        # the fiber read back from the root body is the identity
        G = physics._fiber_matrix(pm, data, r)
        np.testing.assert_allclose(G[:3, :3], np.eye(3), atol=1e-9)
        np.testing.assert_allclose(G[:2, 3], 0.0, atol=1e-9)


def test_every_base_variable_drives_a_hinge_whose_angle_is_that_variable() -> None:
    pm = physics.build_physics_model('snakeboard')
    names = [[mujoco.mj_id2name(pm.model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in ids]
             for ids in pm.shape_joints]
    # alpha1 steers both wheel sets (the back one at -alpha1: its axis points down)
    assert names == [['alpha1__front_wheel_set', 'alpha1__back_wheel_set'], ['alpha2__rotor']]
    back = pm.shape_joints[0][1]
    np.testing.assert_allclose(pm.model.jnt_axis[back], [0, 0, -1], atol=1e-12)


def test_floating_snake_keeps_its_centre_of_mass_and_turns_as_predicted() -> None:
    """Momentum conservation (a law, not the reduction) and the net rotation, dt = 1 ms."""
    res = physics.run_physics('floating_snake', get_gait('floating_snake', 'phi1'), 1)
    assert res.com_drift is not None and res.com_drift < 3e-3   # links are 2 m long
    assert abs(res.net[2] - res.predicted[2]) < 2e-3            # of -0.341 rad
    assert res.max_tracking_error < 1e-3
    # the fiber frame is at the centre of mass: its position is the drift
    assert math.hypot(res.net[0], res.net[1]) <= res.com_drift + 1e-12


def test_kinematic_snake_moves_as_the_no_slip_prediction() -> None:
    res = physics.run_physics('kinematic_snake', get_gait('kinematic_snake', 'phi1'), 1,
                              friction=10.0)
    assert res.com_drift is None
    assert abs(res.predicted[0]) > 2.5                      # a real displacement
    np.testing.assert_allclose(res.net, res.predicted, atol=0.03)


def test_trikke_rolls_and_carries_the_predicted_momentum() -> None:
    """A mixed, purely dynamic gait: the net motion and rho (eq. 5.9) along the run."""
    res = physics.run_physics('trikke', get_gait('trikke', 'phi1'), 1)
    assert abs(res.predicted[0]) > 0.5
    np.testing.assert_allclose(res.net, res.predicted, atol=0.01)
    assert res.rho_max > 0.2 and res.rho_error < 0.02 * res.rho_max


def test_bad_configuration_is_a_clear_error() -> None:
    gait = get_gait('kinematic_snake', 'phi1')
    for bad in (-1.0, 0.0, float('nan'), float('inf')):
        with pytest.raises(GaitError, match='friction must be a positive finite number'):
            physics.run_physics('kinematic_snake', gait, 1, friction=bad)
    with pytest.raises(GaitError, match='timestep must be at most'):
        physics.build_physics_model('kinematic_snake', timestep=0.5)


def test_a_description_mujoco_cannot_build_is_a_model_error() -> None:
    a = symbol('alpha1')
    geared = SystemDescription(
        id='floating_snake', title='geared', section='-', group='SE(2)', base=(a,),
        parameters=(Parameter('m', 1.0),),
        bodies=(Body('a', symbol('m'), 1, (0, 0), 0),
                Body('b', symbol('m'), 1, (sp.cos(2 * a), sp.sin(2 * a)), 2 * a)))
    with pytest.raises(ModelError, match='MuJoCo cannot build it'):
        physics.build_physics_model(geared)


def test_missing_mujoco_is_a_model_error_saying_how_to_install_it(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, 'mujoco', None)
    with pytest.raises(ModelError, match=r"gait_mechanics\[physics\]"):
        physics.import_mujoco()


def test_cli_json_keys_and_prediction(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    out = tmp_path / 'snake.xml'
    assert main(['physics', 'floating_snake', 'phi1', '--cycles', '1', '--json',
                 '--write-mjcf', str(out)]) == 0
    obj = json.loads(capsys.readouterr().out)
    for key in ('system', 'gait', 'cycles', 'fiber_coordinates', 'net', 'predicted',
                'com_drift', 'timestep'):
        assert key in obj
    assert obj['fiber_coordinates'] == ['x', 'y', 'theta']
    assert obj['timestep'] == 1e-3 and obj['com_drift'] < 3e-3
    assert main(['simulate', 'floating_snake', 'phi1', '--json']) == 0
    simulated = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(obj['predicted'], simulated['net'], atol=1e-12)
    model = mujoco.MjModel.from_xml_path(str(out))   # the written model loads on its own
    assert model.nu == 4


@pytest.mark.parametrize('argv, message', [
    (['--friction', '-1'], 'friction must be a positive finite number'),
    (['--timestep', '0'], 'timestep must be a positive finite number'),
])
def test_cli_bad_configuration_exits_2_with_one_line(
        capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> None:
    assert main(['physics', 'kinematic_snake', 'phi1', *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith('error: ') and message in err and '\n' not in err


# -- slow: the library gaits and the trend ----------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize('system_id', ['floating_snake', 'four_link_snake'])
def test_floating_snakes_every_library_gait(system_id: str) -> None:
    # dt = 1 ms: the drift is the integrator's (first order in dt, see the next test); the
    # fastest gait (floating_snake phi2, a wide figure-eight in 2 pi s) drifts 0.036 m
    for spec in library_gaits(system_id):
        res = physics.run_physics(system_id, spec.gait, 1)
        assert res.com_drift < 0.05, (spec.name, res.com_drift)
        assert abs(res.net[2] - res.predicted[2]) < 5e-3 + 0.01 * abs(res.predicted[2]), \
            (spec.name, res.net, res.predicted)


@pytest.mark.slow
def test_floating_snake_error_falls_with_the_time_step() -> None:
    gait = get_gait('floating_snake', 'phi1')
    coarse = physics.run_physics('floating_snake', gait, 1, timestep=1e-3)
    fine = physics.run_physics('floating_snake', gait, 1, timestep=2.5e-4)
    assert fine.com_drift < coarse.com_drift / 2
    assert abs(fine.net[2] - fine.predicted[2]) < abs(coarse.net[2] - coarse.predicted[2]) / 2


@pytest.mark.slow
def test_kinematic_snake_approaches_no_slip_as_friction_rises_and_speed_falls() -> None:
    gait = get_gait('kinematic_snake', 'phi3')
    T = float(gait.period)

    def err(friction: float, period: float) -> float:
        res = physics.run_physics('kinematic_snake', gait, 1, friction=friction,
                                  period=period)
        return float(np.max(np.abs(res.net - res.predicted)))

    slippery, grippy, slow = err(1.0, T), err(10.0, T), err(10.0, 5 * T)
    assert grippy < slippery / 3
    assert slow < grippy / 2


def test_twin_driven_by_100_hz_commands_moves_as_run_physics() -> None:
    """The command-driven twin (the mock bridge's backend) against the direct run."""
    gait = get_gait('trikke', 'phi1')
    direct = physics.run_physics('trikke', gait, 1)
    # the twin starts with its joints at rest (r_dot(0) = 1 rad/s here; the direct run starts
    # moving with it) and follows 100 Hz commands by a first-order hold
    twin = physics.PhysicsTwin('trikke', gait.r(0.0))
    assert twin.state().g.tolist() == [0.0, 0.0, 0.0]
    period = float(gait.period)
    mark = None
    for t in np.arange(0.0, period + 1e-9, 0.01):
        twin.command(float(t), gait.r(float(t)), gait.r_dot(float(t)))
        if mark is None and t >= period / 2:
            mark = twin.snapshot()
            half = twin.state()
    end = twin.advance(period)
    assert abs(end.time - period) <= 1e-3
    assert np.max(np.abs(end.r - gait.r(period))) < 1e-2
    # x moves -0.61 m; the start at rest and the hold cost 0.003 m
    np.testing.assert_allclose(end.g, direct.net, atol=0.01)
    # rewinding to the snapshot and replaying the same commands gives the same state
    twin.restore(mark)
    np.testing.assert_array_equal(twin.state().g, half.g)
    for t in np.arange(0.0, period + 1e-9, 0.01):
        if t > half.time:
            twin.command(float(t), gait.r(float(t)), gait.r_dot(float(t)))
    again = twin.advance(period)
    np.testing.assert_allclose(again.g, end.g, atol=1e-12)


def test_a_pivot_needs_a_body_fixed_to_the_fiber_frame() -> None:
    a = symbol('alpha1')
    swinging = SystemDescription(
        id='pivoting_snake', title='no fixed body', section='-', group='SO(2)', base=(a,),
        parameters=(Parameter('m', 1.0),),
        bodies=(Body('a', symbol('m'), 1, (sp.cos(a), sp.sin(a)), a),
                Body('b', symbol('m'), 1, (2 * sp.cos(a), 2 * sp.sin(a)), a)))
    with pytest.raises(ModelError, match='no body is fixed to the SO\\(2\\) fiber frame'):
        physics.build_physics_model(swinging)
