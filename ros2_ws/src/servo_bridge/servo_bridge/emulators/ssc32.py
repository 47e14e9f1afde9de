"""
Lynxmotion SSC-32 emulator: timed group moves.

A group move starts every servo in it from where it is and brings them to their targets
together: the move lasts ``T`` ms, or longer if a servo's ``S`` speed (us/s) needs longer;
without ``T`` or ``S`` a servo jumps. ``Q`` answers ``+`` until the move is over, ``QP``
answers pulse/10 per channel.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..protocols import DecodeResult, ssc32 as sp
from .base import PtyEmulator

__all__ = ['Ssc32Emulator']


@dataclass
class _Move:
    start_us: float
    target_us: float
    t0: float
    duration: float

    def at(self, t: float) -> float:
        if self.duration <= 0 or t >= self.t0 + self.duration:
            return self.target_us
        s = max(0.0, (t - self.t0) / self.duration)
        return self.start_us + s * (self.target_us - self.start_us)


class Ssc32Emulator(PtyEmulator):
    """An SSC-32U with 32 channels."""

    name = 'ssc32'

    def __init__(self, *, home_us: float = 1500.0, version: str = 'SSC32-V2.50USB',
                 **kwargs: Any) -> None:
        """Create the emulator; servos start at ``home_us``."""
        super().__init__(**kwargs)
        self.version = version
        self.moves = [_Move(home_us, home_us, 0.0, 0.0) for _ in range(sp.MAX_CHANNELS)]
        self._now = 0.0
        self._group_end = 0.0
        self._frozen: dict[int, float] = {}

    def decode(self, buf: bytes) -> DecodeResult[sp.Ssc32Command]:
        """Decode one command line."""
        return sp.decode_command(buf)

    def update(self, dt: float) -> None:
        """Time is read from the clock when positions are asked for."""

    def on_stall(self) -> None:
        """Freeze every servo where it is."""
        import time

        t = time.monotonic()
        for ch, move in enumerate(self.moves):
            pos = self._frozen.setdefault(ch, move.at(t))
            self.moves[ch] = _Move(pos, pos, t, 0.0)

    def position_us(self, channel: int, t: float | None = None) -> float:
        """Return a channel's pulse width now (or at ``t``)."""
        import time

        with self.lock:
            return self.moves[channel].at(time.monotonic() if t is None else t)

    def handle(self, frame: sp.Ssc32Command, now: float) -> bytes:
        """Apply a command; return the reply."""
        if not self.faults.stall:
            self._frozen.clear()
        if isinstance(frame, sp.GroupMove):
            duration = (frame.time_ms or 0) / 1000.0
            starts = {m.channel: self.moves[m.channel].at(now) for m in frame.moves}
            for m in frame.moves:
                if m.speed:
                    duration = max(duration, abs(m.pulse_us - starts[m.channel]) / m.speed)
            for m in frame.moves:
                self.moves[m.channel] = _Move(starts[m.channel], float(m.pulse_us), now,
                                              duration)
            self._group_end = now + duration
            return b''
        if isinstance(frame, sp.QueryMovement):
            return sp.encode_movement_reply(now < self._group_end)
        if isinstance(frame, sp.QueryPulse):
            return sp.encode_pulses_reply(tuple(self.moves[c].at(now) for c in frame.channels))
        return sp.encode_version_reply(self.version)
