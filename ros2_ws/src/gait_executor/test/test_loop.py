"""The fixed-rate loop driven by a fake clock: exact tick times, misses counted, no drift."""

import random

from gait_executor.loop import FixedRateLoop
import pytest


class FakeClock:
    """A clock that only moves when the loop sleeps or a tick 'works'."""

    def __init__(self, start=1000.0, oversleep=None):
        self.now = start
        self.oversleep = oversleep or (lambda: 0.0)
        self.sleeps = []

    def clock(self):
        return self.now

    def sleep(self, duration):
        self.sleeps.append(duration)
        self.now += duration + self.oversleep()


def test_exact_tick_times_on_absolute_deadlines():
    fake = FakeClock()
    seen = []
    loop = FixedRateLoop(100.0, lambda d, k: seen.append((d, k, fake.now)),
                         clock=fake.clock, sleep=fake.sleep)
    stats = loop.run(max_ticks=500)
    assert [k for _, k, _ in seen] == list(range(500))
    for deadline, k, woke in seen:
        assert deadline == pytest.approx(1000.0 + k * 0.01, abs=1e-9)
        assert woke == pytest.approx(deadline, abs=1e-9)
    assert stats.ticks == 500 and stats.misses == 0
    assert stats.lateness_max == pytest.approx(0.0, abs=1e-9)


def test_misses_are_counted_and_never_bunched():
    fake = FakeClock()
    woke = []

    def tick(deadline, k):
        woke.append((k, fake.now))
        if k == 3:
            fake.now += 0.025  # this tick overruns 2.5 periods

    loop = FixedRateLoop(100.0, tick, clock=fake.clock, sleep=fake.sleep)
    stats = loop.run(max_ticks=10)
    indices = [k for k, _ in woke]
    # The overrun ends at t0 + 0.055: deadline 4 (t0 + 0.04) is skipped and counted, deadline
    # 5 (t0 + 0.05) runs once, late; nothing runs twice to catch up.
    assert indices == [0, 1, 2, 3, 5, 6, 7, 8, 9, 10]
    assert stats.misses == 1
    times = dict(woke)
    assert times[5] == pytest.approx(1000.055)
    assert times[6] == pytest.approx(1000.06)  # back on the grid
    assert stats.lateness_max == pytest.approx(0.005)


def test_no_drift_with_random_oversleep():
    rng = random.Random(7)
    fake = FakeClock(oversleep=lambda: rng.uniform(0.0, 0.003))
    seen = []
    loop = FixedRateLoop(100.0, lambda d, k: seen.append((k, fake.now - (1000.0 + k * 0.01))),
                         clock=fake.clock, sleep=fake.sleep)
    stats = loop.run(max_ticks=2000)
    # Lateness stays bounded by one oversleep; it does not grow with the tick count.
    assert max(late for _, late in seen) <= 0.003 + 1e-9
    assert max(late for k, late in seen if k > 1900) <= 0.003 + 1e-9
    assert stats.misses == 0 and stats.ticks == 2000
    assert 0.0 < stats.lateness_p50 < stats.lateness_p99 <= stats.lateness_max <= 0.003 + 1e-9


def test_stop_from_the_tick_ends_the_loop():
    fake = FakeClock()
    loop = FixedRateLoop(50.0, lambda d, k: loop.stop() if k == 4 else None,
                         clock=fake.clock, sleep=fake.sleep)
    assert loop.run().ticks == 5


@pytest.mark.parametrize('rate', [0.0, -5.0, float('nan'), float('inf')])
def test_bad_rate_is_refused(rate):
    with pytest.raises(ValueError, match='rate_hz must be a positive finite number'):
        FixedRateLoop(rate, lambda d, k: None)
