"""
A fixed-rate loop that sleeps to absolute monotonic deadlines (pure Python, no ROS).

Tick k is due at ``t0 + k / rate_hz``: deadlines are computed from the start, never from the
previous wake-up, so timing errors do not accumulate (no drift). A tick that wakes after its
successor's deadline has passed counts the skipped deadlines as misses and resumes at the next
future deadline: missed ticks are never run in a burst to catch up. Lateness (wake-up time
minus deadline) is kept for the p50/p99/max statistics. The clock and the sleeper are
injectable, so tests drive the loop with a fake clock.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
import math
import threading
import time

import numpy as np

__all__ = ['FixedRateLoop', 'LoopStats']


@dataclass(frozen=True)
class LoopStats:
    """Timing statistics of a loop since its start (lateness in seconds)."""

    ticks: int
    misses: int
    lateness_p50: float
    lateness_p99: float
    lateness_max: float


class FixedRateLoop:
    """
    Call ``tick(deadline, index)`` at ``rate_hz`` on absolute deadlines.

    :param rate_hz: ticks per second (> 0).
    :param tick: called once per tick with the tick's deadline (clock seconds) and index k.
    :param clock: monotonic clock in seconds (default :func:`time.monotonic`).
    :param sleep: sleeper taking a duration in seconds (default :func:`time.sleep`).
    :param window: number of recent lateness samples kept for p50/p99.
    """

    def __init__(self, rate_hz: float, tick: Callable[[float, int], None], *,
                 clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep, window: int = 20000) -> None:
        if not math.isfinite(rate_hz) or rate_hz <= 0.0:
            raise ValueError(f'rate_hz must be a positive finite number, got {rate_hz!r}.')
        self.rate_hz = float(rate_hz)
        self.period = 1.0 / self.rate_hz
        self._tick = tick
        self._clock = clock
        self._sleep = sleep
        self._lateness: deque[float] = deque(maxlen=window)
        self._lock = threading.Lock()
        self.ticks = 0
        self.misses = 0
        self.lateness_max = 0.0
        self.start_time: float | None = None
        self._stop = threading.Event()

    def stop(self) -> None:
        """Ask :meth:`run` to return after the current tick."""
        self._stop.set()

    def stats(self) -> LoopStats:
        """Return the statistics so far (thread-safe)."""
        with self._lock:
            samples = np.fromiter(self._lateness, dtype=float)
            ticks, misses, worst = self.ticks, self.misses, self.lateness_max
        if samples.size == 0:
            return LoopStats(ticks, misses, 0.0, 0.0, worst)
        p50, p99 = np.percentile(samples, [50.0, 99.0])
        return LoopStats(ticks, misses, float(p50), float(p99), worst)

    def run(self, max_ticks: int | None = None) -> LoopStats:
        """
        Run until :meth:`stop` (or ``max_ticks`` ticks); return the statistics.

        :param max_ticks: stop after this many ticks (None = until stopped).
        """
        t0 = self._clock()
        self.start_time = t0
        k = 0
        while not self._stop.is_set() and (max_ticks is None or self.ticks < max_ticks):
            deadline = t0 + k * self.period
            now = self._clock()
            while now < deadline and not self._stop.is_set():
                self._sleep(deadline - now)
                now = self._clock()
            with self._lock:
                lateness = max(0.0, now - deadline)
                self._lateness.append(lateness)
                self.lateness_max = max(self.lateness_max, lateness)
                self.ticks += 1
            self._tick(deadline, k)
            # The next deadline in the future; the ones already past are misses.
            after = self._clock()
            k_next = k + 1
            due = math.floor((after - t0) / self.period)
            if due > k_next:
                with self._lock:
                    self.misses += due - k_next
                k_next = due
            k = k_next
        return self.stats()
