"""
Basicmicro RoboClaw emulator: two DC motors with quadrature encoders.

Each motor follows a reference: in speed mode the reference speed ramps toward the command
at the commanded acceleration; in position mode (commands 65-67) a trapezoidal profile
(acceleration, cruise speed, deceleration) runs toward the target count. The motor itself is
first order (time constant ``tau``) with a proportional position correction, so the encoder
converges to the reference. Writes are answered ``0xFF``; a write with a bad CRC is ignored,
as the controller does.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

from ..protocols import DecodeResult, roboclaw as rp
from .base import PtyEmulator

__all__ = ['MotorState', 'RoboclawEmulator']


@dataclass
class MotorState:
    """One motor: encoder (counts), speed (qpps), and its reference profile."""

    encoder: float = 0.0
    speed: float = 0.0
    mode: str = 'speed'
    ref_position: float = 0.0
    ref_speed: float = 0.0
    target_speed: float = 0.0
    target_position: float = 0.0
    accel: float = 1e9
    deccel: float = 1e9
    max_speed: float = 0.0

    def step(self, dt: float, tau: float, kp: float) -> None:
        """Advance by ``dt`` seconds."""
        if self.mode == 'position':
            err = self.target_position - self.ref_position
            cruise = math.copysign(min(self.max_speed, math.sqrt(2.0 * self.deccel * abs(err))),
                                   err)
            limit = self.accel if abs(cruise) > abs(self.ref_speed) else self.deccel
            self.ref_speed += max(-limit * dt, min(limit * dt, cruise - self.ref_speed))
            new = self.ref_position + self.ref_speed * dt
            if (self.target_position - new) * err <= 0:
                new, self.ref_speed = self.target_position, 0.0
            self.ref_position = new
        else:
            self.ref_speed += max(-self.accel * dt, min(self.accel * dt,
                                                        self.target_speed - self.ref_speed))
            self.ref_position += self.ref_speed * dt
        command = self.ref_speed + kp * (self.ref_position - self.encoder)
        self.speed += (command - self.speed) * min(1.0, dt / tau)
        self.encoder += self.speed * dt


class RoboclawEmulator(PtyEmulator):
    """A RoboClaw 2x7A at ``address`` (default 0x80)."""

    name = 'roboclaw'

    def __init__(self, *, address: int = 0x80, tau: float = 0.01, kp: float = 40.0,
                 version: str = 'USB Roboclaw 2x7a v4.1.34', **kwargs: Any) -> None:
        """Create the emulator; encoders start at 0."""
        super().__init__(**kwargs)
        self.address = address
        self.tau = tau
        self.kp = kp
        self.version = version
        self.motors = [MotorState(), MotorState()]

    def decode(self, buf: bytes) -> DecodeResult[rp.Request]:
        """Decode one packet."""
        return rp.decode_request(buf)

    def corrupt_crc(self, reply: bytes) -> bytes:
        """Flip the low CRC byte of a read reply (an ack has no CRC)."""
        if len(reply) < 3:
            return reply
        return reply[:-1] + bytes((reply[-1] ^ 0x5A,))

    def update(self, dt: float) -> None:
        """Advance both motors in steps of at most 1 ms."""
        steps = max(1, min(1000, math.ceil(dt / 0.001)))
        h = dt / steps
        for motor in self.motors:
            for _ in range(steps):
                motor.step(h, self.tau, self.kp)

    def on_stall(self) -> None:
        """Hold the motors still: a stalled motor has zero speed and its reference waits."""
        for motor in self.motors:
            motor.speed = 0.0
            motor.ref_position = motor.encoder
            motor.ref_speed = 0.0

    def _speed(self, motor: MotorState, speed: float, accel: float | None) -> None:
        motor.mode = 'speed'
        motor.target_speed = float(speed)
        motor.accel = float(accel) if accel else 1e9
        motor.ref_position = motor.encoder
        motor.ref_speed = motor.speed

    def _position(self, motor: MotorState, accel: int, speed: int, deccel: int,
                  position: int) -> None:
        if motor.mode != 'position':
            motor.ref_position = motor.encoder
            motor.ref_speed = motor.speed
        motor.mode = 'position'
        motor.accel = float(accel) or 1e9
        motor.deccel = float(deccel) or 1e9
        motor.max_speed = float(speed)
        motor.target_position = float(position)

    def handle(self, frame: rp.Request, now: float) -> bytes:
        """Apply a packet; return the reply."""
        if frame.address != self.address:
            return b''
        c, a = frame.command, frame.args
        m1, m2 = self.motors
        if frame.is_read:
            if c == rp.CMD_READ_VERSION:
                return rp.encode_reply(self.address, c, self.version)
            if c in (rp.CMD_READ_ENCODER_M1, rp.CMD_READ_ENCODER_M2):
                value = round(self.motors[c - rp.CMD_READ_ENCODER_M1].encoder)
                value = (value + 2**31) % 2**32 - 2**31
                return rp.encode_reply(self.address, c, (value, 0x80 if value >= 0 else 0x82))
            if c in (rp.CMD_READ_SPEED_M1, rp.CMD_READ_SPEED_M2):
                value = round(self.motors[c - rp.CMD_READ_SPEED_M1].speed)
                return rp.encode_reply(self.address, c, (value, 1 if value < 0 else 0))
            if c == rp.CMD_READ_ENCODERS:
                return rp.encode_reply(self.address, c, tuple(round(m.encoder)
                                                              for m in self.motors))
            return rp.encode_reply(self.address, c, tuple(round(m.speed)
                                                          for m in self.motors))
        if c == rp.CMD_RESET_ENCODERS:
            for m in self.motors:
                m.encoder = m.ref_position = m.target_position = 0.0
        elif c == rp.CMD_MIXED_DUTY:
            for m, duty in zip(self.motors, a, strict=True):
                self._speed(m, duty / 32767 * 10000, None)
        elif c in (rp.CMD_M1_SPEED, rp.CMD_M2_SPEED):
            self._speed(self.motors[c - rp.CMD_M1_SPEED], a[0], None)
        elif c == rp.CMD_MIXED_SPEED:
            self._speed(m1, a[0], None)
            self._speed(m2, a[1], None)
        elif c in (rp.CMD_M1_SPEED_ACCEL, rp.CMD_M2_SPEED_ACCEL):
            self._speed(self.motors[c - rp.CMD_M1_SPEED_ACCEL], a[1], a[0])
        elif c == rp.CMD_MIXED_SPEED_ACCEL:
            self._speed(m1, a[1], a[0])
            self._speed(m2, a[2], a[0])
        elif c in (rp.CMD_M1_SPEED_ACCEL_DECCEL_POSITION, rp.CMD_M2_SPEED_ACCEL_DECCEL_POSITION):
            self._position(self.motors[c - rp.CMD_M1_SPEED_ACCEL_DECCEL_POSITION], *a[:4])
        elif c == rp.CMD_MIXED_SPEED_ACCEL_DECCEL_POSITION:
            self._position(m1, *a[0:4])
            self._position(m2, *a[4:8])
        return bytes((rp.ACK,))

    def encoders(self) -> list[float]:
        """Return both encoder counts."""
        with self.lock:
            return [m.encoder for m in self.motors]

    def speeds(self) -> list[float]:
        """Return the speed of each motor in qpps."""
        with self.lock:
            return [m.speed for m in self.motors]
