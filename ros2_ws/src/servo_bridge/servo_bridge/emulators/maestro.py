"""
Pololu Maestro emulator: servo channels with the Maestro's speed and acceleration limits.

Dynamics as the User's Guide describes them: a channel moves toward its target no faster
than its speed limit (units of 0.25 us per 10 ms; 0 = unlimited) and changes its speed no
faster than its acceleration limit (0.25 us per 10 ms per 80 ms; 0 = unlimited), braking so
that it stops at the target. Get Errors reports (and clears) serial protocol and CRC errors.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

from ..protocols import DecodeResult, maestro as mp, ProtocolError
from .base import PtyEmulator

__all__ = ['MaestroEmulator', 'ServoState']

#: quarter-us per second in one speed unit (1 qus / 10 ms) and per s^2 in one acceleration
#: unit (1 qus / 10 ms / 80 ms).
QUS_PER_S = 100.0
QUS_PER_S2 = 1250.0


@dataclass
class ServoState:
    """One channel: target and position in quarter-microseconds, speed, limits."""

    target: int = 6000
    position: float = 6000.0
    velocity: float = 0.0
    speed: int = 0
    acceleration: int = 0

    def step(self, dt: float) -> None:
        """Advance by ``dt`` seconds."""
        if self.target == 0:
            self.velocity = 0.0
            return
        err = self.target - self.position
        if err == 0:
            self.velocity = 0.0
            return
        vmax = self.speed * QUS_PER_S if self.speed else math.inf
        if not self.acceleration:
            if math.isinf(vmax):
                self.position = float(self.target)
                self.velocity = 0.0
                return
            move = math.copysign(min(abs(err), vmax * dt), err)
            self.position += move
            self.velocity = move / dt if dt else 0.0
            return
        amax = self.acceleration * QUS_PER_S2
        want = math.copysign(min(vmax, math.sqrt(2.0 * amax * abs(err))), err)
        dv = max(-amax * dt, min(amax * dt, want - self.velocity))
        self.velocity += dv
        new = self.position + self.velocity * dt
        if (self.target - new) * err <= 0:
            new, self.velocity = float(self.target), 0.0
        self.position = new


class MaestroEmulator(PtyEmulator):
    """A Mini Maestro with ``channels`` servos (compact and Pololu protocol, optional CRC)."""

    name = 'maestro'

    def __init__(self, *, channels: int = 24, device_number: int = 12, crc: bool = False,
                 home_us: float = 1500.0, **kwargs: Any) -> None:
        """Create the emulator; servos start at ``home_us``."""
        super().__init__(**kwargs)
        self.device_number = device_number
        self.crc = crc
        home = round(home_us * 4)
        self.servos = [ServoState(home, float(home)) for _ in range(channels)]
        self.errors = 0

    def decode(self, buf: bytes) -> DecodeResult[mp.MaestroPacket]:
        """Decode one command."""
        return mp.decode_command(buf, crc=self.crc)

    def on_protocol_error(self, exc: ProtocolError) -> None:
        """Record the error bit the Maestro would set."""
        self.errors |= mp.ERR_SERIAL_CRC if 'CRC' in str(exc) else mp.ERR_SERIAL_PROTOCOL

    def update(self, dt: float) -> None:
        """Advance every servo in steps of at most 1 ms."""
        steps = max(1, min(1000, math.ceil(dt / 0.001)))
        h = dt / steps
        for servo in self.servos:
            if servo.position != servo.target or servo.velocity:
                for _ in range(steps):
                    servo.step(h)

    def _servo(self, channel: int) -> ServoState:
        if channel >= len(self.servos):
            self.errors |= mp.ERR_SERIAL_PROTOCOL
            raise IndexError(channel)
        return self.servos[channel]

    def handle(self, frame: mp.MaestroPacket, now: float) -> bytes:
        """Apply a command; return the reply."""
        if frame.device is not None and frame.device != self.device_number:
            return b''
        cmd = frame.command
        try:
            if isinstance(cmd, mp.SetTarget):
                self._servo(cmd.channel).target = cmd.target
            elif isinstance(cmd, mp.SetMultipleTargets):
                for i, target in enumerate(cmd.targets):
                    self._servo(cmd.first_channel + i).target = target
            elif isinstance(cmd, mp.SetSpeed):
                self._servo(cmd.channel).speed = cmd.speed
            elif isinstance(cmd, mp.SetAcceleration):
                self._servo(cmd.channel).acceleration = cmd.acceleration
            elif isinstance(cmd, mp.GetPosition):
                servo = self._servo(cmd.channel)
                value = 0 if servo.target == 0 else round(servo.position)
                return mp.encode_position_reply(value)
            elif isinstance(cmd, mp.GetMovingState):
                return mp.encode_moving_state_reply(
                    any(s.position != s.target for s in self.servos if s.target))
            elif isinstance(cmd, mp.GetErrors):
                errors, self.errors = self.errors, 0
                return mp.encode_errors_reply(errors)
            elif isinstance(cmd, mp.GoHome):
                for servo in self.servos:
                    servo.target = 0
        except IndexError:
            return b''
        return b''

    def positions_us(self) -> list[float]:
        """Return every channel's position in microseconds."""
        with self.lock:
            return [s.position / 4.0 for s in self.servos]

    def targets_us(self) -> list[float]:
        """Return every channel's target in microseconds."""
        with self.lock:
            return [s.target / 4.0 for s in self.servos]
