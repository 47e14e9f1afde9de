"""
Tests of the trajectory sampler, named and shaped like joint_trajectory_controller's own.

References are independent of the code: polynomials sampled at the knots (a quintic/cubic
interpolant must reproduce them exactly), the knot values themselves, and hand-made bad input.
"""

import math

from gait_executor.sampler import (
    check_trajectory, JointLimit, Trajectory, TrajectoryPoint, TrajectorySampler)
import numpy as np
import pytest

JOINTS = ('joint1', 'joint2', 'joint3')


def _traj(names, points, stamp=0.0, tid='t'):
    return Trajectory(tuple(names), tuple(points), stamp, tid)


def _pt(t, p, v=(), a=()):
    return TrajectoryPoint(float(t), tuple(p), tuple(v), tuple(a))


def test_jumbled_joint_order():
    s = TrajectorySampler(JOINTS)
    traj = _traj(['joint3', 'joint1', 'joint2'], [_pt(1.0, [3.0, 1.0, 2.0])])
    assert s.set_trajectory(traj, now=10.0) == ''
    state = s.sample(11.5)
    assert state.positions.tolist() == [1.0, 2.0, 3.0]
    assert not state.active


def test_partial_joint_list():
    s = TrajectorySampler(JOINTS, initial_positions=[0.5, -0.5, 0.25])
    traj = _traj(['joint2'], [_pt(1.0, [2.0], [0.0]), _pt(2.0, [1.0], [0.0])])
    assert s.set_trajectory(traj, now=0.0) == ''
    for t in np.linspace(0.0, 2.5, 11):
        state = s.sample(float(t))
        assert state.positions[0] == 0.5 and state.positions[2] == 0.25
        assert state.velocities[0] == 0.0 and state.velocities[2] == 0.0
    assert s.current().positions[1] == 1.0


def test_linear_interpolation_between_knots():
    s = TrajectorySampler(JOINTS[:1])
    s.set_trajectory(_traj(['joint1'], [_pt(0.0, [0.0]), _pt(2.0, [4.0])]), now=0.0)
    state = s.sample(0.5)
    assert state.positions[0] == pytest.approx(1.0)
    assert state.velocities[0] == pytest.approx(2.0)


@pytest.mark.parametrize('degree', [3, 5])
def test_interpolation_reproduces_a_polynomial_of_its_degree(degree):
    # Knots taken from a polynomial of the interpolant's degree: the sampled curve must be
    # that polynomial between the knots, whatever the (uneven) knot spacing.
    coeffs = np.array([0.3, -1.0, 0.7, 0.4, -0.2, 0.05])[:degree + 1]
    poly = np.polynomial.Polynomial(coeffs)
    knots = [0.0, 0.4, 1.1, 1.5, 2.6]
    points = []
    for t in knots:
        v = (poly.deriv(1)(t),)
        a = (poly.deriv(2)(t),) if degree == 5 else ()
        points.append(_pt(t, [poly(t)], v, a))
    s = TrajectorySampler(['joint1'])
    assert s.set_trajectory(_traj(['joint1'], points), now=0.0) == ''
    for t in np.linspace(0.0, 2.6, 57)[:-1]:
        state = s.sample(float(t))
        assert state.positions[0] == pytest.approx(poly(t), abs=1e-12)
        assert state.velocities[0] == pytest.approx(poly.deriv(1)(t), abs=1e-11)


def test_interpolation_continuity_of_position_and_velocity_at_knots():
    rng = np.random.default_rng(3)
    points = [_pt(0.5 * (i + 1), rng.normal(size=3), rng.normal(size=3), rng.normal(size=3))
              for i in range(6)]
    s = TrajectorySampler(JOINTS)
    assert s.set_trajectory(_traj(JOINTS, points), now=0.0) == ''
    for p in points[:-1]:
        t = p.time_from_start
        before, after = s.sample(t - 1e-9), s.sample(t + 1e-9)
        np.testing.assert_allclose(before.positions, p.positions, atol=1e-7)
        np.testing.assert_allclose(after.positions, p.positions, atol=1e-7)
        np.testing.assert_allclose(before.velocities, p.velocities, atol=1e-6)
        np.testing.assert_allclose(after.velocities, p.velocities, atol=1e-6)
        np.testing.assert_allclose(after.accelerations, p.accelerations, atol=1e-5)


def test_trajectory_starts_from_the_current_state_when_first_point_is_later():
    s = TrajectorySampler(['joint1'], initial_positions=[1.0])
    s.set_trajectory(_traj(['joint1'], [_pt(1.0, [3.0], [0.0])]), now=5.0)
    assert s.sample(5.0).positions[0] == pytest.approx(1.0)
    assert s.sample(5.5).positions[0] == pytest.approx(2.0)  # symmetric cubic: midpoint


def test_trajectory_replace_starts_from_commanded_state_without_jump():
    s = TrajectorySampler(['joint1'])
    s.set_trajectory(_traj(['joint1'], [_pt(1.0, [1.0], [0.0], [0.0]),
                                        _pt(2.0, [2.0], [0.0], [0.0])]), now=0.0)
    before = s.sample(0.7)
    # The new trajectory's first knot is far away; the commanded state must not jump.
    s.set_trajectory(_traj(['joint1'], [_pt(1.0, [-3.0], [0.0], [0.0])], tid='new'), now=0.7)
    after = s.sample(0.7 + 1e-6)
    assert after.positions[0] == pytest.approx(before.positions[0], abs=1e-5)
    assert after.velocities[0] == pytest.approx(before.velocities[0], abs=1e-3)
    assert s.trajectory_id == 'new'
    assert s.sample(1.7).positions[0] == pytest.approx(-3.0)


def test_stamp_zero_starts_now_and_future_stamp_starts_then():
    s = TrajectorySampler(['joint1'])
    s.set_trajectory(_traj(['joint1'], [_pt(1.0, [1.0])], stamp=20.0), now=10.0)
    assert s.sample(15.0).positions[0] == 0.0  # holds until the stamp
    assert s.sample(20.5).positions[0] == pytest.approx(0.5)
    s2 = TrajectorySampler(['joint1'])
    s2.set_trajectory(_traj(['joint1'], [_pt(1.0, [1.0])], stamp=0.0), now=10.0)
    assert s2.sample(10.5).positions[0] == pytest.approx(0.5)


def test_ignore_old_trajectory():
    s = TrajectorySampler(['joint1'])
    s.set_trajectory(_traj(['joint1'], [_pt(10.0, [1.0])]), now=0.0)
    reason = s.set_trajectory(_traj(['joint1'], [_pt(1.0, [5.0])], stamp=50.0, tid='old'),
                              now=100.0)
    assert reason.startswith('old trajectory')
    assert s.trajectory_id == 't'  # the running one goes on
    assert s.sample(5.0).positions[0] == pytest.approx(0.5)


def test_cancel_holds_position():
    s = TrajectorySampler(['joint1'])
    s.set_trajectory(_traj(['joint1'], [_pt(2.0, [2.0])]), now=0.0)
    held = s.sample(1.0).positions[0]
    s.hold(1.0)
    for t in (1.5, 3.0, 10.0):
        state = s.sample(t)
        assert state.positions[0] == held and state.velocities[0] == 0.0
        assert not state.active


def test_pause_then_resume_continues_where_it_paused():
    s = TrajectorySampler(['joint1'])
    s.set_trajectory(_traj(['joint1'], [_pt(0.0, [0.0]), _pt(2.0, [2.0])]), now=0.0)
    s.sample(0.5)
    assert s.pause(0.5)
    assert s.sample(3.0).positions[0] == pytest.approx(0.5)
    assert s.resume(3.0)
    assert s.sample(3.5).positions[0] == pytest.approx(1.0)
    assert not s.resume(3.6)


LIMITS = {'joint1': JointLimit(-1.0, 1.0, 2.0, 10.0)}


@pytest.mark.parametrize('traj, expected', [
    (_traj(['joint1'], []), 'empty trajectory'),
    (_traj([], [_pt(1.0, [])]), 'empty trajectory: no joint names'),
    (_traj(['joint1'], [_pt(1.0, [0.0]), _pt(1.0, [0.1])]), 'point 1: time_from_start 1.0 is'),
    (_traj(['joint1'], [_pt(2.0, [0.0]), _pt(1.0, [0.1])]), 'not after the previous point'),
    (_traj(['joint1'], [_pt(-1.0, [0.0])]), 'negative time_from_start'),
    (_traj(['joint1', 'joint2'], [_pt(1.0, [0.0])]), 'positions has 1 values, expected 2'),
    (_traj(['joint1'], [_pt(1.0, [0.0], [0.0]), _pt(2.0, [0.0])]),
     'point 1: velocities has 0 values, expected 1'),
    (_traj(['joint1'], [_pt(1.0, [math.nan])]), "joint 'joint1': non-finite position nan"),
    (_traj(['joint1'], [_pt(1.0, [0.0], [math.inf])]), 'non-finite velocity inf'),
    (_traj(['joint9'], [_pt(1.0, [0.0])]), "unknown joint 'joint9'"),
    (_traj(['joint1', 'joint1'], [_pt(1.0, [0.0, 0.0])]), "duplicate joint name 'joint1'"),
    (_traj(['joint1'], [_pt(1.0, [1.5])]), "joint 'joint1': position 1.5 outside the limits"),
    (_traj(['joint1'], [_pt(1.0, [0.5], [-2.5])]), 'velocity -2.5 exceeds the limit 2.0'),
    (_traj(['joint1'], [_pt(1.0, [0.5], [0.0], [11.0])]), 'acceleration 11.0 exceeds'),
    (_traj(['joint1'], [_pt(1.0, [0.5])], stamp=1.0), 'old trajectory'),
])
def test_each_rejection_reason(traj, expected):
    reason = check_trajectory(traj, JOINTS, LIMITS, now=100.0)
    assert expected in reason
    s = TrajectorySampler(JOINTS, LIMITS, initial_positions=[0.25, 0.0, 0.0])
    assert expected in s.set_trajectory(traj, now=100.0)
    assert s.sample(101.0).positions[0] == 0.25  # rejected: nothing moves


def test_knot_exactly_on_the_limits_is_accepted():
    traj = _traj(['joint1'], [_pt(1.0, [1.0], [2.0], [-10.0])])
    assert check_trajectory(traj, JOINTS, LIMITS, now=0.0) == ''
