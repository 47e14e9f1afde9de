"""
The digital twin behind the mock bridge: simulated actuators plus the robot's body motion.

Pure Python (no ROS). Joint commands (position and velocity, stamped) drive simulated joints:

- between two commands the command signal is the cubic Hermite interpolant of the two
  (position, velocity) samples, so the twin's time base is the commands' stamps, not their
  arrival times (DDS jitter does not distort the motion);
- each joint follows the command through a first-order lag ``y_dot = (u - y) / lag``
  (``lag = 0``: the joint is the command), clamped to the joint's velocity and position limits;
- the body follows the reduced equations of the mechanics core (eqs. 5.7-5.9) for the
  simulated shape r(t): ``xi = -A(r) r_dot + Gamma_bar(r) rho`` and
  ``rho_dot = r_dot^T Sigma(r) r_dot`` (plus the residual ``(c . r_dot) rho`` where f is no
  integrating factor for the parameters, ``CompiledModel.momentum_residual``), integrated on
  the group (``g <- g exp(h xi)``) with the midpoint rule on ``substep``-second steps. A
  system with momentum keeps coasting with ``xi = Gamma_bar(r) rho`` after the joints stop,
  as the physical robot would without friction.
- motion the twin makes on its own (``advance``: no command has arrived for a while) is
  provisional: a command that arrives late, stamped inside that stretch and at most
  ``REVISION_WINDOW`` seconds after the previous command, rewinds the twin to the previous
  command and replays the stretch with it (counted in ``revisions``), so a stalled mock
  process does not turn the commands queued meanwhile into a hold. A command stamped before
  the previous one is out of order and is dropped (counted in ``stale_commands``).

The model is any object with the CompiledModel contract: ``group``, ``l``, ``k``,
``has_momentum``, ``A(r)``, ``Gamma_bar(r)``, ``Sigma(r)`` (vectorised over trailing axes).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math
from typing import Any

from gait_mechanics.interpolation import cubic_hermite
import numpy as np

__all__ = ['REVISION_WINDOW', 'DigitalTwin', 'JointMap', 'TwinError', 'TwinState']

#: A late command stamped at most this many seconds after the previous command revises the
#: motion the twin made on its own since (see the module docstring).
REVISION_WINDOW = 2.0


class TwinError(ValueError):
    """Bad twin settings or a command that does not fit the twin's joints."""


@dataclass(frozen=True)
class JointMap:
    """
    Joints of the twin: ``joint = offset + gain * base`` and the joint limits.

    Arrays have one entry per joint (base-variable order); ``inf`` = no limit.
    """

    names: tuple[str, ...]
    gain: tuple[float, ...]
    offset: tuple[float, ...]
    position_min: tuple[float, ...]
    position_max: tuple[float, ...]
    max_velocity: tuple[float, ...]

    @classmethod
    def identity(cls, names: Sequence[str]) -> JointMap:
        """Return joints equal to the base variables, unlimited."""
        n = len(names)
        return cls(tuple(names), (1.0,) * n, (0.0,) * n, (-math.inf,) * n, (math.inf,) * n,
                   (math.inf,) * n)


@dataclass(frozen=True)
class TwinState:
    """The twin at one instant: joints (joint units), body pose and velocity, momentum."""

    time: float
    joint_positions: np.ndarray
    joint_velocities: np.ndarray
    pose: np.ndarray
    body_velocity: np.ndarray
    rho: np.ndarray


class DigitalTwin:
    """
    Simulated joints and body of one robot (see the module docstring).

    :param model: a CompiledModel (or any object with its contract).
    :param joints: the joint map and limits.
    :param lag: first-order actuator time constant in seconds (0 = ideal).
    :param substep: integration step in seconds.
    :param initial_joints: joint positions at start (default: the offsets, i.e. base 0).
    """

    def __init__(self, model: Any, joints: JointMap, *, lag: float = 0.0,
                 substep: float = 0.001,
                 initial_joints: Sequence[float] | None = None) -> None:
        if not math.isfinite(lag) or lag < 0.0:
            raise TwinError(f'lag must be >= 0 seconds, got {lag!r}.')
        if not math.isfinite(substep) or substep <= 0.0:
            raise TwinError(f'substep must be > 0 seconds, got {substep!r}.')
        self.model = model
        self.joints = joints
        self.lag = float(lag)
        self.substep = float(substep)
        n = len(joints.names)
        if n != int(model.m):
            raise TwinError(f'the twin has {n} joints but the model has {model.m} base '
                            'variables.')
        self._gain = np.asarray(joints.gain, float)
        self._offset = np.asarray(joints.offset, float)
        self._pmin = np.asarray(joints.position_min, float)
        self._pmax = np.asarray(joints.position_max, float)
        self._vmax = np.asarray(joints.max_velocity, float)
        y0 = self._offset.copy() if initial_joints is None else \
            np.asarray(initial_joints, float)
        self._y = np.clip(y0, self._pmin, self._pmax)
        self._ydot = np.zeros(n)
        self._cmd: tuple[float, np.ndarray, np.ndarray] | None = None
        self._time: float | None = None
        group = model.group
        self._group = group
        self._G = group.matrix(group.identity())
        self._pose = np.asarray(group.identity(), float)
        self._p = int(model.l - model.k) if model.has_momentum else 0
        self._rho = np.zeros(self._p)
        self._xi = np.zeros(int(model.l))
        #: The state where the twin began to advance on its own after the last command (the
        #: point a late command rewinds to); None while commands keep coming.
        self._mark: tuple[Any, ...] | None = None
        self.stale_commands = 0
        self.revisions = 0

    # --- queries ------------------------------------------------------------------------
    def state(self) -> TwinState:
        """Return the current state."""
        return TwinState(self._time if self._time is not None else 0.0, self._y.copy(),
                         self._ydot.copy(), self._pose.copy(), self._xi.copy(),
                         self._rho.copy())

    def base(self, joints: np.ndarray) -> np.ndarray:
        """Return the base variables of joint positions (any trailing shape)."""
        return (joints - self._offset.reshape(-1, *([1] * (joints.ndim - 1)))) / \
            self._gain.reshape(-1, *([1] * (joints.ndim - 1)))

    # --- inputs -------------------------------------------------------------------------
    def command(self, time: float, positions: Sequence[float],
                velocities: Sequence[float] | None = None) -> TwinState:
        """
        Advance to ``time`` following the previous command, then take this one.

        :param time: the command's stamp (seconds; increasing).
        :param positions: commanded joint positions (joint order).
        :param velocities: commanded joint velocities (default: zero).
        :returns: the state at ``time``.
        :raises TwinError: on a wrong number of values or non-finite values.
        """
        p = np.asarray(positions, float)
        v = np.zeros_like(p) if velocities is None or len(velocities) == 0 else \
            np.asarray(velocities, float)
        if p.shape != self._y.shape or v.shape != self._y.shape:
            raise TwinError(f'command needs {self._y.size} positions and velocities, got '
                            f'{p.size} and {v.size}.')
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v)) and math.isfinite(time)):
            raise TwinError('command values must be finite.')
        if self._time is None:
            self._time = float(time)
            if self.lag == 0.0:
                self._y = np.clip(p, self._pmin, self._pmax)
                self._ydot = np.clip(v, -self._vmax, self._vmax)
        elif time < self._time and self._mark is not None and \
                0.0 < time - self._mark[0] <= REVISION_WINDOW:
            # Late: the twin advanced on its own past the stamp of a command that continues
            # the stream. Rewind to the previous command and replay with this one.
            self._restore(self._mark)
            self.revisions += 1
            self._advance(float(time), p, v)
        elif self._cmd is not None and time < self._cmd[0]:
            self.stale_commands += 1  # older than the command already taken
            return self.state()
        elif time > self._time:
            self._advance(float(time), p, v)
        self._cmd = (float(time), p, v)
        self._mark = None
        return self.state()

    def advance(self, time: float) -> TwinState:
        """Advance to ``time`` holding the last command's position (velocity 0) after it."""
        if self._time is None:
            self._time = float(time)
        elif time > self._time:
            if self._mark is None:
                self._mark = self._snapshot()
            hold = self._y.copy() if self._cmd is None else self._cmd[1].copy()
            self._advance(float(time), hold, np.zeros_like(hold), extrapolate=True)
        return self.state()

    # --- provisional motion -------------------------------------------------------------
    def _snapshot(self) -> tuple[Any, ...]:
        return (self._time, self._y.copy(), self._ydot.copy(), self._G.copy(),
                self._pose.copy(), self._rho.copy(), self._xi.copy(), self._cmd)

    def _restore(self, mark: tuple[Any, ...]) -> None:
        (self._time, y, ydot, G, pose, rho, xi, self._cmd) = mark
        self._y, self._ydot, self._G = y.copy(), ydot.copy(), G.copy()
        self._pose, self._rho, self._xi = pose.copy(), rho.copy(), xi.copy()

    # --- integration --------------------------------------------------------------------
    def _command_signal(self, t: np.ndarray, end: float, p1: np.ndarray, v1: np.ndarray,
                        extrapolate: bool) -> tuple[np.ndarray, np.ndarray]:
        """Return the command u(t), u_dot(t) at times t (n_joints, len(t))."""
        n = self._y.size
        if self._cmd is None or extrapolate:
            base = self._y if self._cmd is None else self._cmd[1]
            return np.repeat(base[:, None], t.size, axis=1), np.zeros((n, t.size))
        t0, p0, v0 = self._cmd
        T = end - t0
        if T <= 0.0:
            return np.repeat(p1[:, None], t.size, axis=1), np.repeat(v1[:, None], t.size, 1)
        u, du, _ = cubic_hermite(p0[:, None], v0[:, None], p1[:, None], v1[:, None], T,
                                 (t - t0)[None, :])
        return u, du

    def _advance(self, end: float, p1: np.ndarray, v1: np.ndarray,
                 extrapolate: bool = False) -> None:
        start = float(self._time)  # type: ignore[arg-type]
        steps = max(1, math.ceil((end - start) / self.substep - 1e-9))
        h = (end - start) / steps
        edges = start + h * np.arange(steps + 1)
        mids = 0.5 * (edges[:-1] + edges[1:])
        u_e, du_e = self._command_signal(edges, end, p1, v1, extrapolate)
        # Joint trajectory at the step edges (lag filter, limits).
        y = np.empty((self._y.size, steps + 1))
        ydot = np.empty_like(y)
        y[:, 0], ydot[:, 0] = self._y, self._ydot
        if self.lag == 0.0:
            y[:, 1:] = u_e[:, 1:]
            ydot[:, 1:] = du_e[:, 1:]
            y = np.clip(y, self._pmin[:, None], self._pmax[:, None])
            ydot = np.clip(ydot, -self._vmax[:, None], self._vmax[:, None])
            y[:, 0], ydot[:, 0] = self._y, self._ydot
        else:
            decay = math.exp(-h / self.lag)
            for i in range(steps):
                target = 0.5 * (u_e[:, i] + u_e[:, i + 1])
                nxt = target + (y[:, i] - target) * decay
                rate = np.clip((nxt - y[:, i]) / h, -self._vmax, self._vmax)
                y[:, i + 1] = np.clip(y[:, i] + rate * h, self._pmin, self._pmax)
                ydot[:, i + 1] = np.clip((u_e[:, i + 1] - y[:, i + 1]) / self.lag,
                                         -self._vmax, self._vmax)
        # Shape at the step midpoints and its rate over each step.
        y_mid = 0.5 * (y[:, :-1] + y[:, 1:])
        if self.lag == 0.0:
            _, du_m = self._command_signal(mids, end, p1, v1, extrapolate)
            u_m, _ = self._command_signal(mids, end, p1, v1, extrapolate)
            y_mid = np.clip(u_m, self._pmin[:, None], self._pmax[:, None])
            ydot_mid = np.clip(du_m, -self._vmax[:, None], self._vmax[:, None])
        else:
            ydot_mid = (y[:, 1:] - y[:, :-1]) / h
        r_mid = self.base(y_mid)
        rdot_mid = ydot_mid / self._gain[:, None]
        self._integrate_body(r_mid, rdot_mid, h)
        self._y, self._ydot = y[:, -1].copy(), ydot[:, -1].copy()
        self._time = end

    def _integrate_body(self, r: np.ndarray, rdot: np.ndarray, h: float) -> None:
        model = self.model
        A = np.asarray(model.A(r), float)
        if A.ndim == 2:
            A = A[:, :, None]
        xi = -np.einsum('ijn,jn->in', A, rdot)
        if self._p:
            S = np.asarray(model.Sigma(r), float)
            if S.ndim == 3:
                S = S[:, :, :, None]
            rate = np.einsum('pijn,in,jn->pn', S, rdot, rdot)
            if getattr(model, 'integrating_factor_exact', True) is not False:
                rho_edges = self._rho[:, None] + np.concatenate(
                    [np.zeros((self._p, 1)), np.cumsum(rate * h, axis=1)], axis=1)
            else:
                # f is no integrating factor for these parameters (e.g. the Ch. 8 robot's
                # massive middle link): rho_dot = r_dot^T Sigma r_dot + (c . r_dot) rho.
                # Linear in rho, so each step is the implicit midpoint rule solved exactly.
                c = np.asarray(model.momentum_residual(r), float)
                if c.ndim == 2:
                    c = c[:, :, None]
                b = np.einsum('pjn,jn->pn', c, rdot)
                rho_edges = np.empty((self._p, rate.shape[1] + 1))
                rho_edges[:, 0] = self._rho
                for k in range(rate.shape[1]):
                    half = 0.5 * h * b[:, k]
                    rho_edges[:, k + 1] = ((1 + half) * rho_edges[:, k] + h * rate[:, k]) \
                        / (1 - half)
            rho_mid = 0.5 * (rho_edges[:, :-1] + rho_edges[:, 1:])
            Gb = np.asarray(model.Gamma_bar(r), float)
            if Gb.ndim == 2:
                Gb = Gb[:, :, None]
            xi = xi + np.einsum('ipn,pn->in', Gb, rho_mid)
            self._rho = rho_edges[:, -1].copy()
        steps = self._group.exp_matrix((xi * h).T)
        G = self._G
        for k in range(steps.shape[0]):
            G = G @ steps[k]
        self._G = G
        coords = np.asarray(self._group.coords(G), float)
        for i in getattr(self._group, 'angle_indices', ()):
            # Keep angles continuous (unwrapped) across steps.
            coords[i] += 2 * math.pi * round((self._pose[i] - coords[i]) / (2 * math.pi))
        self._pose = coords
        self._xi = xi[:, -1].copy()
