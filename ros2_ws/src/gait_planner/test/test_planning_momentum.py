"""
Plans that start from the momentum left by the previous motion (no ROS).

Reference: the full constrained Lagrange-d'Alembert dynamics of gait_mechanics.full_dynamics
(inertial coordinates, no reduction, no momentum variable), integrated with DOP853 through
two plans executed one after the other with a hold between them; the second plan is made
from the state the full simulation measures (joint positions and the body velocity xi, as
the planner node reads them from /joint_states and /odom).
"""

from __future__ import annotations

import itertools
import math

from gait_planner import planning as P  # noqa: N812
from gait_mechanics.catalog import get_description
from gait_mechanics.full_dynamics import build_full_dynamics
from gait_mechanics.model import load_model
from gait_common.robot_config import load_robot
from gait_mechanics.simulate import momentum_from_velocity
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import BPoly

#: Seconds the joints hold between the two plans while the body glides on.
HOLD = 0.7

#: One planner for the module's tests: its caches serve them all, as a node's do.
PLANNER = P.Planner()


def _robot_model(robot: str):
    config = load_robot(robot)
    model = load_model(config.system, params=dict(config.parameters) or None,
                       parameter_set=config.parameter_set)
    return config, model


def _shape_path(plan, q_start: np.ndarray, gain: np.ndarray, offset: np.ndarray) -> BPoly:
    """Return the plan's base trajectory as the quintic Hermite spline of its knots."""
    t = np.concatenate([[0.0], plan.times])
    q = np.vstack([q_start, plan.positions])
    v = np.vstack([np.zeros_like(q_start), plan.velocities])
    a = np.vstack([np.zeros_like(q_start), plan.accelerations])
    r, rd, rdd = (q - offset) / gain, v / gain, a / gain
    return BPoly.from_derivatives(t, np.stack([r, rd, rdd], axis=1))


class FullRun:
    """The full dynamics, integrated segment by segment along a prescribed shape."""

    def __init__(self, model, system: str) -> None:
        desc = get_description(system)
        self.dyn = build_full_dynamics(desc, dict(model.parameters))
        self.group = model.group
        self.nl = self.dyn.nl
        self.y = np.zeros(2 * self.nl)  # starts at rest at g = e

    def run(self, r_fn, duration: float, breaks: tuple[float, ...] = ()) -> np.ndarray:
        """Advance by ``duration`` with the shape r_fn(t - t0); return the end pose."""
        nl, dyn = self.nl, self.dyn
        d1, d2 = r_fn.derivative(1), r_fn.derivative(2)

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            r, rd, rdd = r_fn(t), d1(t), d2(t)
            q = np.concatenate([y[:nl], r])
            qd = np.concatenate([y[nl:], rd])
            return np.concatenate([y[nl:], dyn.fiber_acceleration(q, qd, rdd)])

        edges = sorted({0.0, duration, *(b for b in breaks if 0.0 < b < duration)})
        for lo, hi in itertools.pairwise(edges):
            sol = solve_ivp(rhs, (lo, hi), self.y, method='DOP853', rtol=1e-11, atol=1e-11)
            assert sol.success, sol.message
            self.y = sol.y[:, -1]
        return self.y[:nl].copy()

    def body_velocity(self) -> np.ndarray:
        """Return xi = T_g L_g^-1 g_dot at the current state (the body-frame twist)."""
        return self.group.lifted_action(self.y[:self.nl]) @ self.y[self.nl:]


def _relative(group, g0: np.ndarray, g1: np.ndarray) -> np.ndarray:
    rel = np.asarray(group.compose(group.inverse(g0), g1), float)
    for i in group.angle_indices:  # the unwrapped angle difference
        rel[i] = g1[i] - g0[i]
    return rel


def _twist(group: str, xi: np.ndarray) -> tuple[float, ...]:
    if group == 'SE(2)':
        return (xi[0], xi[1], 0.0, 0.0, 0.0, xi[2])
    return (0.0, 0.0, 0.0, 0.0, 0.0, xi[0]) if group == 'SO(2)' else (0, 0, 0, *xi)


@pytest.mark.parametrize(('robot', 'first', 'second'), [
    ('sim_vi_snakeboard', 'KD_phi3', 'PK_phi1'),
    ('sim_snakeboard', 'KD_phi1', 'PD_phi1'),
    # The Ch. 8 robot: no exact integrating factor (the residual c term), joint limits.
    ('vi_snakeboard', 'ch8_KD_phi3', 'ch8_PK_phi2'),
])
def test_second_plan_predicts_the_full_dynamics_from_the_measured_momentum(
        robot: str, first: str, second: str) -> None:
    config, model = _robot_model(robot)
    group = model.group
    names = config.joint_names
    gain = np.array([j.gain for j in config.joints])
    offset = np.array([j.offset for j in config.joints])
    full = FullRun(model, config.system)
    q_start = np.zeros(len(names))
    plan1 = PLANNER.plan(P.PlanRequest(robot=robot, gait=first, cycles=2, period=2.0),
                         current_joints=dict(zip(names, q_start, strict=True)))
    # The first plan ends with the joints at rest and the body gliding on, and says so.
    assert 'keeps gliding' in plan1.message and 'to rest;' not in plan1.message
    g1 = full.run(_shape_path(plan1, q_start, gain, offset), plan1.duration,
                  (plan1.approach_duration, plan1.approach_duration + 2 * plan1.period))
    xi_end = full.body_velocity()
    # The first plan, from rest, is predicted right too (the reference's sanity check).
    assert np.linalg.norm(np.array(plan1.net_displacement) - _relative(group, 0 * g1, g1)) \
        <= 5e-4 * np.linalg.norm(g1)
    assert np.linalg.norm(xi_end[:2]) > 0.02  # gliding: a momentum the next plan must know
    np.testing.assert_allclose(plan1.final_body_velocity, xi_end,
                               atol=1e-4 * (1 + np.linalg.norm(xi_end)))
    q_end = plan1.positions[-1]
    hold = BPoly.from_derivatives(
        [0.0, HOLD], np.stack([np.stack([(q_end - offset) / gain, 0 * q_end, 0 * q_end])] * 2))
    g_start = full.run(hold, HOLD)
    xi = full.body_velocity()
    motion = P.MeasuredMotion(twist=_twist(group.name, xi),
                              joint_velocities=dict.fromkeys(names, 0.0))
    joints_now = dict(zip(names, q_end, strict=True))
    request = P.PlanRequest(robot=robot, gait=second, cycles=3, period=2.0)
    plan2 = PLANNER.plan(request, current_joints=joints_now, motion=motion)
    old = PLANNER.plan(request, current_joints=joints_now)  # the zero-momentum prediction
    g_end = full.run(_shape_path(plan2, q_end, gain, offset), plan2.duration,
                     (plan2.approach_duration, plan2.approach_duration + 3 * plan2.period))
    measured = _relative(group, g_start, g_end)
    scale = np.linalg.norm(measured)
    assert scale > 0.1
    # Within 5e-4 of the displacement (the prediction grid's accuracy), ...
    assert np.linalg.norm(np.array(plan2.net_displacement) - measured) <= 5e-4 * scale
    # ... where the prediction from rest misses by far more (the defect).
    assert np.linalg.norm(np.array(old.net_displacement) - measured) > 0.1 * scale
    assert 'initial momentum rho = ' in plan2.message
    assert 'initial momentum is assumed zero' in old.message
    # The predicted path and the final glide are the same ones the full dynamics gives.
    np.testing.assert_allclose(plan2.final_body_velocity, full.body_velocity(),
                               atol=1e-3 * (1 + np.linalg.norm(full.body_velocity())))


def _random_shapes(model, rng: np.random.Generator, n: int):
    while n:
        r = rng.uniform(-1.2, 1.2, int(model.m))
        if abs(float(model.singular_value(r))) > 0.05:
            n -= 1
            yield r


@pytest.mark.parametrize('system', ['snakeboard', 'vi_snakeboard', 'trikke'])
def test_momentum_from_velocity_inverts_the_reconstruction(system: str) -> None:
    """Eq. 5.9 forward (the model's reconstruct) then inverted: rho comes back exactly."""
    model = load_model(system)
    rng = np.random.default_rng(7)
    p = int(model.l - model.k)
    for r in _random_shapes(model, rng, 25):
        r_dot = rng.normal(size=int(model.m))
        rho = rng.normal(size=p) * 2.0
        xi = np.asarray(model.reconstruct(r, r_dot, rho), float)
        found, unexplained = momentum_from_velocity(model, r, r_dot, xi)
        np.testing.assert_allclose(found, rho, rtol=1e-9, atol=1e-9)
        assert np.linalg.norm(unexplained) < 1e-9 * (1 + np.linalg.norm(xi))
        # A body velocity off the model's reachable set (here: along the constraint
        # directions, orthogonal to Gamma_bar) is left unexplained, not absorbed.
        G = np.asarray(model.Gamma_bar(r), float).reshape(int(model.l), p)
        off = np.linalg.svd(G)[0][:, p:] @ rng.normal(size=int(model.l) - p)
        _, left = momentum_from_velocity(model, r, r_dot, xi + off)
        np.testing.assert_allclose(left, off, atol=1e-9 * (1 + np.linalg.norm(xi)))


def test_a_body_moving_without_momentum_is_reported_as_a_model_violation() -> None:
    """Purely mechanical (zero momentum by assumption): motion at rest is not hidden."""
    config, model = _robot_model('sim_floating_snake')
    names = config.joint_names
    joints = dict.fromkeys(names, 0.0)
    request = P.PlanRequest(robot='sim_floating_snake', gait='phi1', cycles=1)
    still = PLANNER.plan(request, current_joints=joints,
                         motion=P.MeasuredMotion(twist=(0.0,) * 6))
    moving = PLANNER.plan(request, current_joints=joints,
                          motion=P.MeasuredMotion(twist=(0.2, 0.0, 0.0, 0.0, 0.0, 0.1)))
    assert 'model violated' not in still.message and 'momentum' not in still.message
    assert 'model violated: the body moves at [0.2, 0, 0.1]' in moving.message
    assert moving.initial_momentum == () and moving.net_displacement == still.net_displacement
    # Joint velocities explain the body velocity of a purely mechanical system (xi = -A r_dot).
    r_dot = np.array([0.4, -0.3])
    xi = -np.asarray(model.A(np.zeros(2)), float) @ r_dot
    explained = PLANNER.plan(request, current_joints=joints, motion=P.MeasuredMotion(
        twist=_twist('SE(2)', xi), joint_velocities=dict(zip(names, r_dot, strict=True))))
    assert 'model violated' not in explained.message
    assert 'the joints were moving' in explained.message


def test_without_odometry_the_plan_says_it_assumes_zero_momentum() -> None:
    request = P.PlanRequest(robot='sim_vi_snakeboard', gait='KD_phi1', cycles=1)
    joints = {'joint1': 0.0, 'joint2': 0.0}
    plan = PLANNER.plan(request, current_joints=joints,
                        motion=P.MeasuredMotion(missing='no /odom received'))
    assert 'no /odom received: the initial momentum is assumed zero' in plan.message
    assert plan.initial_momentum == (0.0,)
    # At rest (a zero twist) the measured momentum is zero and the prediction the same.
    rest = PLANNER.plan(request, current_joints=joints,
                        motion=P.MeasuredMotion(twist=(0.0,) * 6))
    assert rest.initial_momentum == (0.0,)
    np.testing.assert_allclose(rest.net_displacement, plan.net_displacement, atol=1e-12)


@pytest.mark.parametrize('bad', [(0.0,) * 5, (math.nan,) * 6])
def test_a_malformed_twist_is_a_plan_error(bad: tuple[float, ...]) -> None:
    with pytest.raises(P.PlanError, match='six finite numbers'):
        PLANNER.plan(P.PlanRequest(robot='sim_vi_snakeboard', gait='KD_phi1'),
                     current_joints={'joint1': 0.0, 'joint2': 0.0},
                     motion=P.MeasuredMotion(twist=bad))


def test_body_velocity_from_twist_picks_the_group_components() -> None:
    twist = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
    assert P.body_velocity_from_twist('SE(2)', twist).tolist() == [1.0, 2.0, 6.0]
    assert P.body_velocity_from_twist('SO(2)', twist).tolist() == [6.0]
    assert P.body_velocity_from_twist('SO(3)', twist).tolist() == [4.0, 5.0, 6.0]
