"""
gait_mechanics.poses against independent truths.

scipy's rotations, homogeneous matrices, complex numbers and the Hamilton product written
out here.
"""

from __future__ import annotations

import cmath
import math

from gait_mechanics.lie import SE2, SO2, SO3
from gait_mechanics.poses import (
    body_velocity_from_twist, compose, compose_all, from_pose_fields, interpolate_pose, inverse,
    matrix_to_quaternion, quaternion_to_matrix, quaternion_to_yaw, relative, relative_path,
    to_pose_fields, twist_from_body_velocity, yaw_to_quaternion)
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

angle = st.floats(-10.0, 10.0, allow_nan=False)
coord = st.floats(-5.0, 5.0, allow_nan=False)
se2 = st.tuples(coord, coord, angle)
quat = st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 4).filter(
    lambda q: np.linalg.norm(q) > 1e-3)
# SO(3) coordinates away from the gimbal lock beta = +-pi/2 (where alpha, gamma are not unique)
so3 = st.tuples(st.floats(-math.pi + 1e-6, math.pi - 1e-6), st.floats(-1.5, 1.5),
                st.floats(-math.pi + 1e-6, math.pi - 1e-6))


def hamilton(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return the quaternion product a b, (x, y, z, w) order."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz])


def same_rotation(q1: np.ndarray, q2: np.ndarray) -> bool:
    return min(np.abs(q1 - q2).max(), np.abs(q1 + q2).max()) < 1e-9


def homogeneous(g: tuple[float, float, float]) -> np.ndarray:
    c, s = math.cos(g[2]), math.sin(g[2])
    return np.array([[c, -s, g[0]], [s, c, g[1]], [0.0, 0.0, 1.0]])


def abg(rotation: Rotation) -> np.ndarray:
    """(alpha, beta, gamma) with R = Rz(gamma) Ry(beta) Rx(alpha) (intrinsic Z-Y-X)."""
    return rotation.as_euler('ZYX')[::-1]


# --- quaternions and yaw ----------------------------------------------------------------------

@given(angle, angle)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_quaternion_of_a_yaw_sum_is_the_product_of_the_quaternions(a: float, b: float) -> None:
    assert same_rotation(yaw_to_quaternion(a + b),
                         hamilton(yaw_to_quaternion(a), yaw_to_quaternion(b)))


@given(angle)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_yaw_round_trip_and_scipy(yaw: float) -> None:
    q = yaw_to_quaternion(yaw)
    assert same_rotation(q, Rotation.from_euler('z', yaw).as_quat())
    wrapped = math.remainder(yaw, 2 * math.pi)
    assert abs(math.remainder(float(quaternion_to_yaw(q)) - wrapped, 2 * math.pi)) < 1e-9


@given(quat)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_quaternion_matrix_is_scipys_and_orthonormal(q: tuple[float, ...]) -> None:
    R = quaternion_to_matrix(q)
    assert np.allclose(R, Rotation.from_quat(q).as_matrix(), atol=1e-12)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    back = matrix_to_quaternion(R)
    assert back[3] >= 0.0 and np.linalg.norm(back) == pytest.approx(1.0)
    assert same_rotation(back, np.asarray(q) / np.linalg.norm(q))
    # yaw: the heading of the rotated x axis, from scipy's matrix
    M = Rotation.from_quat(q).as_matrix()
    if np.hypot(M[0, 0], M[1, 0]) > 1e-6:       # x axis not vertical: the yaw is defined
        yaw = math.atan2(M[1, 0], M[0, 0])
        assert abs(math.remainder(float(quaternion_to_yaw(q)) - yaw, 2 * math.pi)) < 1e-9


def test_matrix_to_quaternion_near_half_turns_and_batched() -> None:
    """Every branch of Shepperd's method: half turns about x, y, z and the identity."""
    rots = Rotation.from_rotvec([[math.pi, 0, 0], [0, math.pi, 0], [0, 0, math.pi],
                                 [0, 0, 0], [math.pi - 1e-9, 1e-7, 0], [1.0, -2.0, 0.5]])
    q = matrix_to_quaternion(rots.as_matrix())
    assert q.shape == (6, 4)
    for mine, theirs in zip(q, rots.as_quat(), strict=True):
        assert same_rotation(mine, theirs)


def test_zero_quaternion_reads_as_the_identity_and_bad_shapes_are_errors() -> None:
    assert np.allclose(quaternion_to_matrix((0, 0, 0, 0)), np.eye(3))
    assert float(quaternion_to_yaw((0, 0, 0, 0))) == 0.0
    with pytest.raises(ValueError, match='4 components'):
        quaternion_to_matrix((0, 0, 1))
    with pytest.raises(ValueError, match='3 x 3'):
        matrix_to_quaternion(np.eye(2))


# --- group products ---------------------------------------------------------------------------

@given(se2, se2)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_se2_composition_is_the_homogeneous_matrix_product(g: tuple, h: tuple) -> None:
    gh = compose(SE2, g, h)
    assert np.allclose(homogeneous(tuple(gh)), homogeneous(g) @ homogeneous(h), atol=1e-9)
    assert gh[2] == pytest.approx(g[2] + h[2])        # planar angles add, unwrapped
    p = complex(g[0], g[1]) + cmath.exp(1j * g[2]) * complex(h[0], h[1])
    assert gh[:2] == pytest.approx([p.real, p.imag], abs=1e-9)


@given(se2, se2)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_se2_inverse_and_relative(a: tuple, b: tuple) -> None:
    inv = inverse(SE2, a)
    assert np.allclose(homogeneous(tuple(inv)), np.linalg.inv(homogeneous(a)), atol=1e-9)
    rel = relative(SE2, a, b)
    assert np.allclose(homogeneous(tuple(rel)), np.linalg.inv(homogeneous(a)) @ homogeneous(b),
                       atol=1e-9)
    assert rel[2] == pytest.approx(b[2] - a[2])
    assert compose(SE2, a, rel) == pytest.approx(np.array(b), abs=1e-9)


@given(angle, angle)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_so2_products(a: float, b: float) -> None:
    assert compose(SO2, [a], [b]) == pytest.approx([a + b])
    assert relative(SO2, [a], [b]) == pytest.approx([b - a])
    assert inverse('SO(2)', [a]) == pytest.approx([-a])


@given(so3, so3)
@settings(max_examples=60, deadline=None)
def test_so3_products_against_scipy(a: tuple, b: tuple) -> None:
    ra = Rotation.from_euler('ZYX', a[::-1])
    rb = Rotation.from_euler('ZYX', b[::-1])
    assert np.allclose(SO3.matrix(np.array(a)), ra.as_matrix(), atol=1e-12)
    for mine, theirs in ((compose(SO3, a, b), ra * rb), (inverse(SO3, a), ra.inv()),
                         (relative(SO3, a, b), ra.inv() * rb)):
        assert np.allclose(SO3.matrix(mine), theirs.as_matrix(), atol=1e-9)


def test_relative_path_and_compose_all_unwrap_angles() -> None:
    steps = [(0.1, 0.0, 1.4)] * 4                     # 5.6 rad in all
    net = compose_all(SE2, steps)
    expected = np.eye(3)
    for s in steps:
        expected = expected @ homogeneous(s)
    assert np.allclose(homogeneous(tuple(net)), expected)
    assert net[2] == pytest.approx(5.6)
    path = np.array([compose_all(SE2, steps[:k]) for k in range(5)])
    start = (2.0, -1.0, 3.0)
    moved = np.array([compose(SE2, start, p) for p in path])
    assert relative_path(SE2, moved) == pytest.approx(path)
    assert compose_all(SO3, []) == pytest.approx([0.0, 0.0, 0.0])
    # SO(3): a rotation about x by 4 x 1.2 rad, alpha unwrapped along the path
    assert compose_all(SO3, [(1.2, 0.0, 0.0)] * 4) == pytest.approx([4.8, 0.0, 0.0])


# --- the pose between two samples -------------------------------------------------------------

@pytest.mark.parametrize('group, g0, xi', [
    (SE2, (1.0, -2.0, 0.7), (0.8, 0.3, 1.1)),
    (SO2, (2.9,), (0.9,)),
    (SO3, (0.4, 1.5, -0.3), (0.3, -0.7, 0.5)),        # near the gimbal lock
])
def test_interpolate_pose_is_exact_for_a_constant_body_velocity(group, g0, xi) -> None:
    T = 0.2
    g1 = group.step(g0, xi, T)
    for t in (0.0, 0.03, 0.11, 0.2):
        exact = group.matrix(group.step(g0, xi, t))
        got = interpolate_pose(group, g0, xi, g1, xi, T, t)
        assert np.allclose(group.matrix(got), exact, atol=1e-12)
        assert np.allclose(group.matrix(interpolate_pose(group, g0, None, g1, None, T, t)),
                           exact, atol=1e-12)   # the geodesic, too


def test_interpolate_pose_matches_a_varying_rotation_to_fourth_order() -> None:
    """
    A rotation with angular acceleration: scipy's integration of R' = R hat(w(t)).

    Fourth order in the sample spacing with the dexp correction of the end tangent; without
    it (or with its sign flipped) the error is 300x larger at T = 0.1 s and third order.
    """
    from scipy.integrate import solve_ivp

    def w(t: float) -> np.ndarray:
        return np.array([0.3 + 2.0 * t, -0.5 + t * t, 0.4 - 1.5 * t])

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return (y.reshape(3, 3) @ SO3.hat(w(t))).ravel()

    R0 = Rotation.from_euler('ZYX', [0.2, 1.4, -0.6]).as_matrix()
    errors = []
    for T in (0.1, 0.05):
        sol = solve_ivp(rhs, (0.0, T), R0.ravel(), rtol=1e-12, atol=1e-13, dense_output=True)
        g0, g1 = SO3.coords(R0), SO3.coords(sol.y[:, -1].reshape(3, 3))
        errors.append(max(
            np.abs(SO3.matrix(interpolate_pose(SO3, g0, w(0.0), g1, w(T), T, u * T))
                   - sol.sol(u * T).reshape(3, 3)).max() for u in (0.25, 0.37, 0.5, 0.75)))
    assert errors[0] < 1e-6
    assert errors[0] / errors[1] > 12.0                # fourth order in T (16 in the limit)


# --- ROS pose fields --------------------------------------------------------------------------

@given(se2)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_se2_pose_fields_round_trip(g: tuple) -> None:
    fields = to_pose_fields(SE2, g)
    assert (fields.x, fields.y) == (g[0], g[1])
    assert same_rotation(np.array(fields.quaternion), Rotation.from_euler('z', g[2]).as_quat())
    back = from_pose_fields(SE2, fields.x, fields.y, fields.quaternion)
    assert back[:2] == pytest.approx(g[:2])
    assert abs(math.remainder(back[2] - g[2], 2 * math.pi)) < 1e-9


@given(so3)
@settings(deadline=None)  # no timing limits on a loaded machine
def test_so3_pose_fields_are_scipys_quaternion(g: tuple) -> None:
    fields = to_pose_fields(SO3, g)
    assert (fields.x, fields.y) == (0.0, 0.0)
    assert same_rotation(np.array(fields.quaternion),
                         Rotation.from_euler('ZYX', g[::-1]).as_quat())
    back = from_pose_fields('SO(3)', 0.0, 0.0, fields.quaternion)
    assert back == pytest.approx(np.array(g), abs=1e-8)
    assert back == pytest.approx(abg(Rotation.from_quat(fields.quaternion)), abs=1e-8)


def test_so2_pose_fields_and_batches() -> None:
    fields = to_pose_fields('SO(2)', [2.5])
    assert fields[:2] == (0.0, 0.0)
    assert from_pose_fields(SO2, 7.0, 7.0, fields.quaternion) == pytest.approx([2.5])
    quats = yaw_to_quaternion(np.array([0.1, -0.2, 3.0]))
    assert from_pose_fields(SE2, np.array([1.0, 2.0, 3.0]), np.zeros(3), quats) == \
        pytest.approx(np.array([[1.0, 0.0, 0.1], [2.0, 0.0, -0.2], [3.0, 0.0, 3.0]]))
    with pytest.raises(ValueError, match=r'SE\(2\) pose has 3 coordinates'):
        to_pose_fields(SE2, [1.0, 2.0])
    with pytest.raises(Exception, match='not a known fiber group'):
        to_pose_fields('SE(3)', [0.0])


@pytest.mark.parametrize('group, xi, linear, angular', [
    (SE2, (0.5, -0.2, 1.5), (0.5, -0.2, 0.0), (0.0, 0.0, 1.5)),
    (SO2, (0.7,), (0.0, 0.0, 0.0), (0.0, 0.0, 0.7)),
    (SO3, (0.1, 0.2, 0.3), (0.0, 0.0, 0.0), (0.1, 0.2, 0.3)),
])
def test_twist_and_body_velocity(group, xi, linear, angular) -> None:
    lin, ang = twist_from_body_velocity(group, xi)
    assert lin == pytest.approx(linear) and ang == pytest.approx(angular)
    assert body_velocity_from_twist(group, lin, ang) == pytest.approx(xi)


@pytest.mark.parametrize('group', [SE2, SO2, SO3])
def test_pose_fields_of_many_poses_are_those_of_each_pose(group: object) -> None:
    from gait_mechanics.poses import pose_fields_array, to_pose_fields

    poses = np.random.default_rng(5).uniform(-3.0, 3.0, size=(40, group.dim))
    xs, ys, quats = pose_fields_array(group, poses)
    for k, pose in enumerate(poses):
        one = to_pose_fields(group, pose)
        assert (xs[k], ys[k]) == pytest.approx((one.x, one.y), abs=0.0)
        assert quats[k] == pytest.approx(one.quaternion, abs=1e-15)
