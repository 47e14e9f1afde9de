"""
The prediction of a plan: the body motion its whole trajectory causes (eqs. 5.7-5.9).

No ROS and no caches. :func:`predict` integrates the reduced equations along the trajectory,
approach and departure included, from the initial momentum the measured motion shows
(:func:`initial_momentum`, eq. 5.9 inverted); :func:`glide` says how the body keeps moving
after the joints rest (a mixed system has no friction in the model).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

from gait_mechanics.errors import GaitError
from gait_mechanics.model import CompiledModel
from gait_mechanics.simulate import momentum_from_velocity, predict_motion, Prediction
import numpy as np

from gait_planner.planning_approach import JointSpec
from gait_planner.planning_records import MeasuredMotion, PlanError
from gait_planner.planning_trajectory import Trajectory

__all__ = ['VELOCITY_TOL', 'PredictedMotion', 'body_velocity_from_twist', 'glide',
           'initial_momentum', 'predict']

#: Largest spacing (s) of the prediction grid.
_PREDICTION_SPACING = 0.06
#: A measured or predicted body velocity below this norm (m/s, rad/s) counts as rest.
VELOCITY_TOL = 1e-3


def body_velocity_from_twist(group: str, twist: Sequence[float]) -> np.ndarray:
    """
    Return the body velocity xi of a fiber group from a body-frame twist.

    :param group: 'SE(2)', 'SO(2)' or 'SO(3)'.
    :param twist: ``(vx, vy, vz, wx, wy, wz)`` in the body frame (nav_msgs/Odometry).
    :returns: xi in the group's algebra coordinates: SE(2) ``(vx, vy, wz)``, SO(2) ``(wz,)``,
        SO(3) ``(wx, wy, wz)`` (``R_dot = R hat(xi)``).
    :raises PlanError: on a twist that is not six finite numbers or an unknown group.
    """
    tw = np.asarray(twist, dtype=float).ravel()
    if tw.size != 6 or not np.all(np.isfinite(tw)):
        raise PlanError('the measured twist must be six finite numbers.')
    index = {'SE(2)': [0, 1, 5], 'SO(2)': [5], 'SO(3)': [3, 4, 5]}.get(group)
    if index is None:
        raise PlanError(f'no body velocity for the fiber group {group!r}.')
    return tw[index]


def _vector(values: Sequence[float] | np.ndarray) -> str:
    return '[' + ', '.join(f'{float(v):.4g}' for v in np.ravel(values)) + ']'


def _no_momentum_note(p: int, motion: MeasuredMotion | None, notes: list[str]) -> None:
    """Note why the initial momentum is assumed zero (a system with momentum only)."""
    if not p:
        return
    if motion is None:
        why = 'no measured body velocity'
    else:
        why = motion.missing if motion.twist is None else 'no joint state'
    notes.append(f'{why}: the initial momentum is assumed zero (start at rest)')


def initial_momentum(model: CompiledModel, joints: JointSpec, q0: np.ndarray | None,
                     motion: MeasuredMotion | None, notes: list[str]) -> np.ndarray:
    """
    Return the scaled momentum rho0 the prediction starts from; note how it was found.

    From the measured body velocity and joint state by eq. 5.9 (``simulate.
    momentum_from_velocity``); zero, and said so, when no twist or joint state is measured.
    A measured velocity the model cannot explain (a body moving although its system has no
    momentum, for one) is reported, not hidden.
    """
    p = int(model.l - model.k) if model.has_momentum else 0
    if motion is None or motion.twist is None or q0 is None:
        _no_momentum_note(p, motion, notes)
        return np.zeros(p)
    xi = body_velocity_from_twist(model.group.name, motion.twist)
    qdot = np.array([float(motion.joint_velocities.get(n, 0.0)) for n in joints.names])
    if not np.all(np.isfinite(qdot)):
        raise PlanError('the measured joint velocities are not finite.')
    r = joints.to_base(q0[:, None])[:, 0]
    rho, unexplained = momentum_from_velocity(model, r, qdot / joints.gain, xi)
    if np.linalg.norm(unexplained) > VELOCITY_TOL + 0.01 * np.linalg.norm(xi):
        if p:
            notes.append(f'model violated: the measured body velocity {_vector(xi)} is not '
                         f'-A r_dot + Gamma_bar rho for any rho (unexplained '
                         f'{_vector(unexplained)}); the prediction starts from the best fit')
        else:
            notes.append(f'model violated: the body moves at {_vector(xi)}, but the '
                         f'{model.system_type.replace("_", " ")} model has no momentum '
                         f'(unexplained {_vector(unexplained)}); the prediction assumes none')
    if np.linalg.norm(qdot) > VELOCITY_TOL:
        notes.append(f'the joints were moving ({_vector(qdot)}) when planned: the approach '
                     'assumes they are at rest')
    if not p:
        return np.zeros(0)
    notes.append(f'initial momentum rho = {_vector(rho)} from the measured body velocity '
                 f'{_vector(xi)}')
    return rho


def glide(group: str, xi: np.ndarray, rho: np.ndarray | None) -> str:
    """Return how the body keeps moving after the trajectory ('' when it comes to rest)."""
    if rho is None or np.linalg.norm(xi) <= VELOCITY_TOL:
        return ''
    speed = (f'{math.hypot(xi[0], xi[1]):.3f} m/s and {abs(xi[2]):.3f} rad/s'
             if group == 'SE(2)' else f'{float(np.linalg.norm(xi)):.3f} rad/s')
    return (f'the body keeps gliding at {speed} after the joints rest (predicted momentum '
            f'rho = {_vector(rho)}; no friction in the model)')


@dataclass(frozen=True)
class PredictedMotion:
    """
    The predicted fiber motion over a whole trajectory, from the identity.

    ``motion`` is sampled at ``motion.t`` (approach, cycles, departure); ``cycle_poses``
    (cycles, l) are the poses at the ends of the cycles and ``cycle_displacements`` (cycles,
    l) each cycle's displacement g_k^-1 g_(k+1); ``rho0`` the initial scaled momentum.
    """

    motion: Prediction
    cycle_poses: np.ndarray
    cycle_displacements: np.ndarray
    rho0: np.ndarray


def _prediction_samples(trajectory: Trajectory, joints: JointSpec
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, int]:
    """
    Return times, base values and rates to predict on, and the samples per approach / cycle.

    At most _PREDICTION_SPACING s apart (the curve is smooth; the cubic Hermite interpolation
    of predict_motion is far inside the tolerance there).
    """
    gait, cycles = trajectory.gait, trajectory.cycles
    Ta, Tg = trajectory.approach.duration, trajectory.gait_duration
    Td = trajectory.departure.duration
    n_pa = max(8, math.ceil(Ta / _PREDICTION_SPACING))
    n_pg = max(48, math.ceil(gait.period / _PREDICTION_SPACING))
    tp_a = np.linspace(0.0, Ta, n_pa + 1)
    tp_g = np.linspace(0.0, Tg, cycles * n_pg + 1)
    tp_d = np.linspace(0.0, Td, max(8, math.ceil(Td / _PREDICTION_SPACING)) + 1)
    qpa, vpa, _ = trajectory.approach_at(tp_a)
    qpd, vpd, _ = trajectory.departure_at(tp_d)
    t = np.concatenate([tp_a, Ta + tp_g[1:], Ta + Tg + tp_d[1:]])
    r = np.concatenate([joints.to_base(qpa), gait.r(tp_g)[:, 1:], joints.to_base(qpd)[:, 1:]],
                       axis=1)
    r_dot = np.concatenate([vpa / joints.gain[:, None], gait.r_dot(tp_g)[:, 1:],
                            vpd[:, 1:] / joints.gain[:, None]], axis=1)
    return t, r, r_dot, n_pa, n_pg


def predict(model: CompiledModel, joints: JointSpec, trajectory: Trajectory,
            motion: MeasuredMotion | None, notes: list[str]) -> PredictedMotion:
    """
    Predict the body motion over the whole trajectory, approach included (eqs. 5.7-5.9).

    The body may still move from the previous motion (a mixed system glides on without
    friction): the prediction starts from the measured momentum, not from rest.

    :raises PlanError: When the prediction fails or is not finite.
    """
    t, r, r_dot, n_pa, n_pg = _prediction_samples(trajectory, joints)
    rho0 = initial_momentum(model, joints, trajectory.measured_q0, motion, notes)
    try:
        pred = predict_motion(model, t, r, r_dot=r_dot, substeps=1, rho0=rho0)
    except GaitError as exc:
        raise PlanError(f'prediction failed: {exc}') from exc
    if not np.all(np.isfinite(pred.g)):
        raise PlanError('prediction failed: the motion is not finite (singular shape).')
    cycles = trajectory.cycles
    g = np.asarray(pred.g)
    bounds = g[n_pa + np.arange(0, cycles + 1) * n_pg]
    group = model.group
    displacements = np.array([group.coords(np.linalg.solve(group.matrix(bounds[k]),
                                                           group.matrix(bounds[k + 1])))
                              for k in range(cycles)], dtype=float)
    return PredictedMotion(pred, g[n_pa + np.arange(1, cycles + 1) * n_pg], displacements,
                           rho0)
