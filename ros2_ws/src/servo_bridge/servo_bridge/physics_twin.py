"""
The MuJoCo backend of the mock bridge: the robot's joints and body in a physics engine.

Pure Python (no ROS), the same contract as :class:`servo_bridge.twin.DigitalTwin`
(``command``, ``advance``, ``state``, ``joints``, ``lag``, ``revisions``,
``stale_commands``), so the node drives either. The model is
:func:`gait_mechanics.physics.build_physics_model`'s, generated from the system
description (bodies, masses, inertias, wheels in frictional contact, hinges tracked by
servos); nothing of the reduction moves it. Joint commands are mapped to base variables
(``base = (joint - offset) / gain``, within the joint limits) and tracked by the servos:

- between two commands the servo target is the cubic Hermite of the two (position,
  velocity) samples (:meth:`gait_mechanics.physics.PhysicsTwin.follow`), as the reduced twin
  interpolates them: the time base is the commands' stamps;
- ``advance`` (no command for a while) holds the last commanded position, velocity 0, and
  the body coasts or stops as the physics has it;
- the revision window and the stale-command rule are the reduced twin's
  (:data:`servo_bridge.twin.REVISION_WINDOW`): a late command stamped inside a stretch the
  twin advanced on its own rewinds the whole MuJoCo state (``snapshot``/``restore``) and
  replays the stretch with it.

The measured joints are MuJoCo's hinge angles (``joint = offset + gain * r``); the pose is
the fiber read back from the root body (``g = T_root h(r)^-1``, from the identity at the
start) and the body velocity ``g^-1 g_dot`` from MuJoCo's velocities. ``rho`` is not
reported (MuJoCo has no reduced momentum; empty). mujoco and sympy are imported when the
twin is built, never at module level.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import math
from typing import Any

import numpy as np

from servo_bridge.twin import JointMap, REVISION_WINDOW, TwinError, TwinState

__all__ = ['PhysicsJointTwin']


class PhysicsJointTwin:
    """
    MuJoCo twin of one robot's joints and body (see the module docstring).

    :param system: catalog id of the robot's system.
    :param joints: the joint map and limits.
    :param params: parameter overrides; ``parameter_set`` a named set.
    :param friction: wheel/floor Coulomb coefficient (> 0).
    :param timestep: physics step (s, > 0, at most 0.01).
    :param servo_bandwidth: servo natural frequency (rad/s; None: 0.25 / timestep).
    :param initial_joints: joint positions at start (default: the offsets, i.e. base 0).
    :raises TwinError: bad settings; a description MuJoCo cannot build; mujoco missing.
    """

    #: Ideal joints have no lag; the servos' own dynamics are MuJoCo's.
    lag = 0.0

    def __init__(self, system: str, joints: JointMap, *,
                 params: Mapping[str, float] | None = None,
                 parameter_set: str | None = None, friction: float = 10.0,
                 timestep: float = 1e-3, servo_bandwidth: float | None = None,
                 initial_joints: Sequence[float] | None = None) -> None:
        from gait_mechanics.errors import GaitError, ModelError
        from gait_mechanics.physics import build_physics_model, PhysicsTwin

        self.joints = joints
        self._gain = np.asarray(joints.gain, float)
        self._offset = np.asarray(joints.offset, float)
        self._pmin = np.asarray(joints.position_min, float)
        self._pmax = np.asarray(joints.position_max, float)
        self._vmax = np.asarray(joints.max_velocity, float)
        y0 = self._offset.copy() if initial_joints is None else \
            np.asarray(initial_joints, float)
        y0 = np.clip(y0, self._pmin, self._pmax)
        try:
            physics = build_physics_model(system, params, parameter_set, friction=friction,
                                          timestep=timestep, servo_bandwidth=servo_bandwidth)
            if len(joints.names) != len(physics.shape_joints):
                raise TwinError(f'the twin has {len(joints.names)} joints but the model has '
                                f'{len(physics.shape_joints)} base variables.')
            self._twin = PhysicsTwin(system, self._base(y0), params=params,
                                     parameter_set=parameter_set, physics=physics)
        except (GaitError, ModelError) as exc:
            raise TwinError(str(exc)) from None
        self.physics = physics
        self.timestep = float(physics.timestep)
        self._error = GaitError
        #: ROS time (s) of the simulation's time 0; set by the first command or advance.
        self._origin: float | None = None
        #: The last command taken: (twin time, base positions, base velocities).
        self._cmd: tuple[float, np.ndarray, np.ndarray] | None = None
        #: Where the twin began to advance on its own (the point a late command rewinds to).
        self._mark: tuple[Any, ...] | None = None
        self.stale_commands = 0
        self.revisions = 0

    def _base(self, joints: np.ndarray) -> np.ndarray:
        return (np.asarray(joints, float) - self._offset) / self._gain

    def _now(self) -> float:
        return self._twin.time if self._origin is None else self._origin + self._twin.time

    # --- queries ------------------------------------------------------------------------
    def state(self) -> TwinState:
        """Return the current state: joints in joint units, the fiber pose, body velocity."""
        s = self._twin.state()
        return TwinState(self._now(), self._offset + self._gain * s.r, self._gain * s.r_dot,
                         s.g.copy(), self._twin.body_velocity(), np.zeros(0))

    # --- inputs -------------------------------------------------------------------------
    def command(self, time: float, positions: Sequence[float],
                velocities: Sequence[float] | None = None) -> TwinState:
        """
        Advance to ``time`` along the previous command and this one, then take this one.

        :raises TwinError: on a wrong number of values, non-finite values, or a diverged
            simulation.
        """
        n = len(self.joints.names)
        p = np.asarray(positions, float)
        v = np.zeros_like(p) if velocities is None or len(velocities) == 0 else \
            np.asarray(velocities, float)
        if p.shape != (n,) or v.shape != (n,):
            raise TwinError(f'command needs {n} positions and velocities, got {p.size} and '
                            f'{v.size}.')
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v)) and math.isfinite(time)):
            raise TwinError('command values must be finite.')
        r = self._base(np.clip(p, self._pmin, self._pmax))
        rd = np.clip(v, -self._vmax, self._vmax) / self._gain
        try:
            if self._origin is None:
                self._origin = float(time)
                self._twin.command(0.0, r, rd)
            else:
                t = float(time) - self._origin
                now = self._twin.time
                if t < now and self._mark is not None and \
                        0.0 < t - self._mark[0] <= REVISION_WINDOW:
                    # late: rewind to the previous command and replay with this one
                    self._twin.restore(self._mark[1])
                    self._cmd = self._mark[2]
                    self.revisions += 1
                    self._twin.follow(t, r, rd)
                elif self._cmd is not None and t < self._cmd[0]:
                    self.stale_commands += 1
                    return self.state()
                else:
                    self._twin.follow(max(t, now), r, rd)
        except self._error as exc:
            raise TwinError(str(exc)) from None
        self._cmd = (float(time) - self._origin, r, rd)
        self._mark = None
        return self.state()

    def advance(self, time: float) -> TwinState:
        """Advance to ``time`` holding the last command's position (velocity 0)."""
        if self._origin is None:
            self._origin = float(time)
            return self.state()
        t = float(time) - self._origin
        if t > self._twin.time + self.timestep:
            if self._mark is None:
                # (the last command's stamp: a late command must be newer than it)
                since = self._twin.time if self._cmd is None else self._cmd[0]
                self._mark = (since, self._twin.snapshot(), self._cmd)
            hold = self._twin.state().r if self._cmd is None else self._cmd[1]
            try:
                self._twin.command(self._twin.time, hold, np.zeros_like(hold))
                self._twin.advance(t)
            except self._error as exc:
                raise TwinError(str(exc)) from None
        return self.state()
