"""
Fiber poses as numbers: rotations, quaternions, group products and ROS pose fields (numpy).

The one place the suite converts between a fiber pose and what ROS messages carry, and
composes poses; no ROS types here (the nodes copy the plain numbers into their messages).

- Quaternions are ``(x, y, z, w)`` (the field order of ``geometry_msgs/Quaternion``),
  Hamilton's convention, the rotation ``R(q) v = q v q*``. A zero quaternion (which is no
  rotation) reads as the identity; a quaternion of any other norm is normalised.
- Yaw is the rotation about z; for a general rotation, the z angle of the intrinsic Z-Y-X
  (yaw, pitch, roll) decomposition, which for ``R = Rz(gamma) Ry(beta) Rx(alpha)`` is gamma.
- Group operations are those of :mod:`gait_mechanics.lie` (fiber coordinates in and out:
  SE(2) ``(x, y, theta)``, SO(2) ``(theta,)``, SO(3) ``(alpha, beta, gamma)`` with
  ``L_g = Rz(gamma) Ry(beta) Rx(alpha)``, errata 7.1.2); this module adds the relative pose
  with the planar angle unwrapped, products along paths, and the pose between two samples.
- In a ROS pose (``nav_msgs/Odometry``, ``nav_msgs/Path``) an SE(2) pose is the position
  ``(x, y)`` and the rotation by theta about z; an SO(2) or SO(3) pose is an orientation at
  the origin. The twist is the body velocity xi in the child (body) frame: SE(2) ``(linear.x,
  linear.y, angular.z)``, SO(2) ``angular.z``, SO(3) the body angular velocity.

Functions take leading batch dimensions (``(..., 4)`` quaternions, ``(..., dim)`` poses)
unless said otherwise.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from gait_mechanics.interpolation import cubic_hermite
from gait_mechanics.lie import group_by_name, LieGroup, SE2, SO2, SO3

__all__ = [
    'PoseFields',
    'body_velocity_from_twist',
    'compose',
    'compose_all',
    'from_pose_fields',
    'group_of',
    'interpolate_pose',
    'inverse',
    'matrix_to_quaternion',
    'pose_fields_array',
    'quaternion_to_matrix',
    'quaternion_to_yaw',
    'relative',
    'relative_path',
    'to_pose_fields',
    'twist_from_body_velocity',
    'yaw_to_quaternion',
]

_IDENTITY_Q = np.array([0.0, 0.0, 0.0, 1.0])


# --- rotations --------------------------------------------------------------------------------

def _unit(q: object) -> np.ndarray:
    """Return q normalised, shape (..., 4); the zero quaternion becomes the identity."""
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (4,):
        raise ValueError(f'a quaternion has 4 components (x, y, z, w), got shape {q.shape}.')
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    zero = norm == 0.0
    return np.where(zero, _IDENTITY_Q, q / np.where(zero, 1.0, norm))


def yaw_to_quaternion(yaw: object) -> np.ndarray:
    """Return the quaternion (x, y, z, w) of the rotation by ``yaw`` about z, (..., 4)."""
    half = 0.5 * np.asarray(yaw, dtype=float)
    zero = np.zeros_like(half)
    return np.stack([zero, zero, np.sin(half), np.cos(half)], -1)


def quaternion_to_yaw(q: object) -> np.ndarray:
    """
    Return the yaw of the rotation q, in (-pi, pi], shape (...).

    ``atan2(2 (w z + x y), 1 - 2 (y^2 + z^2))``: the angle of the rotated x axis projected
    on the xy plane, i.e. ``atan2(R[1, 0], R[0, 0])`` (exact for a rotation about z).
    """
    x, y, z, w = np.moveaxis(_unit(q), -1, 0)
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_to_matrix(q: object) -> np.ndarray:
    """Return the rotation matrix of the quaternion q (x, y, z, w), shape (..., 3, 3)."""
    x, y, z, w = np.moveaxis(_unit(q), -1, 0)
    rows = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return np.stack([np.stack(r, -1) for r in rows], -2)


def matrix_to_quaternion(R: object) -> np.ndarray:
    """
    Return the unit quaternion (x, y, z, w) of the rotation matrix R, with ``w >= 0``.

    Shepperd's method: the largest of ``w, x, y, z`` (from the trace and the diagonal) is
    taken from its square root and the other three from the off-diagonal sums and differences,
    so no division is by a small number.
    """
    R = np.asarray(R, dtype=float)
    if R.shape[-2:] != (3, 3):
        raise ValueError(f'a rotation matrix is 3 x 3, got shape {R.shape}.')
    m00, m11, m22 = R[..., 0, 0], R[..., 1, 1], R[..., 2, 2]
    d21, d02, d10 = R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], \
        R[..., 1, 0] - R[..., 0, 1]
    s01, s02, s12 = R[..., 0, 1] + R[..., 1, 0], R[..., 0, 2] + R[..., 2, 0], \
        R[..., 1, 2] + R[..., 2, 1]
    # 4 x^2 = 1 + m00 - m11 - m22, ..., 4 w^2 = 1 + trace (one candidate per largest term)
    big = np.stack([1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22,
                    1 + m00 + m11 + m22], -1)
    k = np.argmax(big, axis=-1)
    r = np.sqrt(np.maximum(np.take_along_axis(big, k[..., None], -1)[..., 0], 0.0))
    inv = 0.5 / np.where(r > 0, r, 1.0)
    cands = np.stack([
        np.stack([0.5 * r, s01 * inv, s02 * inv, d21 * inv], -1),   # x largest
        np.stack([s01 * inv, 0.5 * r, s12 * inv, d02 * inv], -1),   # y largest
        np.stack([s02 * inv, s12 * inv, 0.5 * r, d10 * inv], -1),   # z largest
        np.stack([d21 * inv, d02 * inv, d10 * inv, 0.5 * r], -1),   # w largest
    ], -2)
    q = np.take_along_axis(cands, k[..., None, None].repeat(4, -1), -2)[..., 0, :]
    q = np.where(q[..., 3:] < 0, -q, q)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


# --- group operations -------------------------------------------------------------------------

def group_of(group: LieGroup | str) -> LieGroup:
    """Return the fiber group given as a :class:`LieGroup` or by name ('SE(2)', ...)."""
    if isinstance(group, LieGroup):
        return group
    return group_by_name(str(group))


def _planar(group: LieGroup) -> bool:
    return group is SE2 or group is SO2


def compose(group: LieGroup | str, g: object, h: object) -> np.ndarray:
    """
    Return the coordinates of ``g h`` (:meth:`LieGroup.compose`).

    In SE(2) and SO(2) the angle is ``g_theta + h_theta`` itself (planar rotations add), not
    wrapped into (-pi, pi].
    """
    grp = group_of(group)
    g_arr, h_arr = np.asarray(g, dtype=float), np.asarray(h, dtype=float)
    out = np.asarray(grp.compose(g_arr, h_arr), dtype=float)
    if _planar(grp):
        i = grp.angle_indices[0]
        out[..., i] = g_arr[..., i] + h_arr[..., i]
    return out


def inverse(group: LieGroup | str, g: object) -> np.ndarray:
    """Return the coordinates of ``g^-1`` (:meth:`LieGroup.inverse`; planar angle ``-theta``)."""
    grp = group_of(group)
    g_arr = np.asarray(g, dtype=float)
    out = np.asarray(grp.inverse(g_arr), dtype=float)
    if _planar(grp):
        i = grp.angle_indices[0]
        out[..., i] = -g_arr[..., i]
    return out


def relative(group: LieGroup | str, a: object, b: object) -> np.ndarray:
    """
    Return ``a^-1 b``: the pose b seen from the body frame of the pose a.

    In SE(2) and SO(2) the angle is ``b_theta - a_theta`` itself (planar rotations add), so
    an unwrapped angle stays unwrapped; in SO(3) the coordinates of the product.
    """
    grp = group_of(group)
    return compose(grp, inverse(grp, a), b)


def relative_path(group: LieGroup | str, poses: object) -> np.ndarray:
    """
    Return ``g_0^-1 g_k`` for each pose ``g_k`` of a path (coordinates, shape (n, dim)).

    Angle coordinates are unwrapped along the path, so that a turn of more than pi stays a
    turn of more than pi.
    """
    grp = group_of(group)
    poses = np.asarray(poses, dtype=float).reshape(-1, grp.dim)
    rel = relative(grp, poses[0], poses)
    if grp.angle_indices:
        idx = list(grp.angle_indices)
        rel[:, idx] = np.unwrap(rel[:, idx], axis=0)
    return rel


def compose_all(group: LieGroup | str, steps: object) -> np.ndarray:
    """
    Return the product ``h_1 h_2 ... h_n`` of displacements (coordinates, one per row).

    Angle coordinates are unwrapped along the partial products (as along a path); the empty
    product is the identity.
    """
    grp = group_of(group)
    partial = [np.asarray(grp.identity(), dtype=float)]
    for step in np.asarray(steps, dtype=float).reshape(-1, grp.dim):
        partial.append(compose(grp, partial[-1], step))
    products = np.array(partial)
    if grp.angle_indices:
        idx = list(grp.angle_indices)
        products[:, idx] = np.unwrap(products[:, idx], axis=0)
    return products[-1]


def interpolate_pose(group: LieGroup | str, g0: object, xi0: object | None, g1: object,
                     xi1: object | None, T: float, t: float) -> np.ndarray:
    """
    Return the pose at time t in [0, T] between two samples with their body velocities.

    ``g(t) = g0 exp(eta(t))`` with eta the cubic Hermite curve in the Lie algebra from
    ``eta(0) = 0, eta'(0) = xi0`` to ``eta(T) = d = log(g0^-1 g1)``,
    ``eta'(T) = dexp_{-d}^{-1} xi1 ~ xi1 + [d, xi1] / 2 + [d, [d, xi1]] / 12`` (the body
    velocity of ``g0 exp(eta)`` is ``dexp_{-eta} eta'``). Exact for a constant body
    velocity (a circle in SE(2), a steady rotation in SO(3)). Without velocities (None) it
    is the geodesic at constant speed ``g0 exp(t/T d)``. The curve lies on the group in every
    fiber,
    whatever the coordinates do (no Euler-angle interpolation). SE(2) and SO(2) keep g0's
    unwrapped angle (``theta0 + eta_theta(t)``).

    :param g0: pose at t = 0 (coordinates, (dim,)); ``xi0`` its body velocity, or None.
    :param g1: pose at t = T; ``xi1`` its body velocity, or None (both or neither).
    :param T: time between the samples, > 0 (else g0 is returned).
    :returns: coordinates (dim,).
    """
    grp = group_of(group)
    g0 = np.asarray(g0, dtype=float)
    if not T > 0:
        return g0.copy()
    d = np.asarray(grp.log(grp.compose(grp.inverse(g0), g1)), dtype=float)
    t = float(min(max(t, 0.0), T))
    if xi0 is None or xi1 is None:
        eta = d * (t / T)
    else:
        xi0, xi1 = np.asarray(xi0, dtype=float), np.asarray(xi1, dtype=float)
        ad = grp.ad(d)
        end_rate = xi1 + 0.5 * (ad @ xi1) + (ad @ (ad @ xi1)) / 12.0
        eta = cubic_hermite(np.zeros_like(d), xi0, d, end_rate, float(T), t)[0]
    out = np.asarray(grp.coords(grp.matrix(g0) @ grp.exp_matrix(eta)), dtype=float)
    if _planar(grp):
        i = grp.angle_indices[0]
        out[i] = g0[i] + eta[i]
    return out


# --- ROS pose fields --------------------------------------------------------------------------

class PoseFields(NamedTuple):
    """A fiber pose as ROS carries it: position (x, y) and orientation (x, y, z, w)."""

    x: float
    y: float
    quaternion: tuple[float, float, float, float]


def to_pose_fields(group: LieGroup | str, pose: object) -> PoseFields:
    """
    Return the ROS pose fields of one fiber pose (plain floats).

    SE(2) ``(x, y, theta)``: position (x, y), rotation theta about z; SO(2) ``(theta,)``:
    the rotation theta about z at the origin; SO(3) ``(alpha, beta, gamma)``: the rotation
    ``Rz(gamma) Ry(beta) Rx(alpha)`` at the origin.
    """
    grp = group_of(group)
    q = np.asarray(pose, dtype=float).reshape(-1)
    if q.size != grp.dim:
        raise ValueError(f'an {grp.name} pose has {grp.dim} coordinates '
                         f'{grp.coordinates}, got {q.size}.')
    if grp is SO3:
        quat = matrix_to_quaternion(SO3.matrix(q))
    else:
        quat = yaw_to_quaternion(q[-1])
    x, y = (float(q[0]), float(q[1])) if grp is SE2 else (0.0, 0.0)
    return PoseFields(x, y, tuple(float(v) for v in quat))  # type: ignore[arg-type]


def pose_fields_array(
        group: LieGroup | str, poses: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Return the ROS pose fields of many fiber poses at once: x (N,), y (N,), quaternions (N, 4).

    The same conventions as :func:`to_pose_fields`, vectorised (a predicted path of hundreds
    of SO(3) poses costs one matrix-to-quaternion call, not one per pose).
    """
    grp = group_of(group)
    q = np.asarray(poses, dtype=float).reshape(-1, grp.dim)
    quat = matrix_to_quaternion(SO3.matrix(q)) if grp is SO3 else yaw_to_quaternion(q[:, -1])
    zeros = np.zeros(len(q))
    x, y = (q[:, 0], q[:, 1]) if grp is SE2 else (zeros, zeros)
    return x, y, quat


def from_pose_fields(group: LieGroup | str, x: object, y: object,
                     quaternion: object) -> np.ndarray:
    """
    Return the fiber coordinates of ROS pose fields, shape (..., dim).

    The inverse of :func:`to_pose_fields` (angles in (-pi, pi]). SE(2): (x, y, yaw);
    SO(2): (yaw,); SO(3): the (alpha, beta, gamma) of the rotation (:meth:`LieGroup.coords`).
    The position is ignored for SO(2) and SO(3).
    """
    grp = group_of(group)
    if grp is SO3:
        return np.asarray(SO3.coords(quaternion_to_matrix(quaternion)), dtype=float)
    yaw = quaternion_to_yaw(quaternion)
    if grp is SO2:
        return yaw[..., None]
    x_arr, y_arr = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float), yaw)[:2]
    return np.stack([x_arr, y_arr, yaw], -1)


def body_velocity_from_twist(group: LieGroup | str, linear: object,
                             angular: object) -> np.ndarray:
    """
    Return the body velocity xi of a twist in the body frame (linear, angular: (..., 3)).

    SE(2): ``(linear.x, linear.y, angular.z)``; SO(2): ``(angular.z,)``; SO(3): the angular
    velocity.
    """
    grp = group_of(group)
    lin, ang = np.asarray(linear, dtype=float), np.asarray(angular, dtype=float)
    if grp is SE2:
        return np.stack([lin[..., 0], lin[..., 1], ang[..., 2]], -1)
    if grp is SO2:
        return ang[..., 2:3].copy()
    return ang.copy()


def twist_from_body_velocity(group: LieGroup | str,
                             xi: object) -> tuple[np.ndarray, np.ndarray]:
    """Return the twist (linear (..., 3), angular (..., 3)) of the body velocity xi."""
    grp = group_of(group)
    xi = np.asarray(xi, dtype=float)
    lin = np.zeros((*xi.shape[:-1], 3))
    ang = np.zeros((*xi.shape[:-1], 3))
    if grp is SE2:
        lin[..., :2] = xi[..., :2]
        ang[..., 2] = xi[..., 2]
    elif grp is SO2:
        ang[..., 2] = xi[..., 0]
    else:
        ang[...] = xi
    return lin, ang
