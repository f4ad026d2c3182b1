"""The drift-free rate scheduler, on a simulated clock."""

import pytest

from val_lerobot.robots.scheduler import RateScheduler


class SimClock:
    """A clock that advances only by sleeping, plus an oversleep on every sleep (like time.sleep)."""

    def __init__(self, oversleep: float = 0.0):
        self.t = 0.0
        self.oversleep = oversleep

    def __call__(self):
        self.t += 1e-6  # every reading costs a little time, so spin loops terminate
        return self.t

    def sleep(self, s):
        self.t += s + self.oversleep


def test_deadlines_do_not_drift_with_late_wakeups_and_work():
    clock = SimClock(oversleep=0.0008)  # every sleep wakes up 0.8 ms late
    sched = RateScheduler(10, clock=clock, sleep=clock.sleep)
    for _ in range(101):
        sched.wait()
        clock.t += 0.03  # 30 ms of work per tick
        sched.done()
    starts = sched.stats.starts
    # tick k starts at t0 + k/10 (to within the spin granularity), so 100 ticks take exactly 10 s
    assert starts[100] - starts[0] == pytest.approx(10.0, abs=1e-4)
    s = sched.stats.summary()
    assert s["jitter_std_pct"] < 0.1 and s["missed"] == 0
    assert s["work_mean_ms"] == pytest.approx(30.0, abs=0.1)


def test_an_overrun_skips_missed_ticks_instead_of_bursting():
    clock = SimClock()
    sched = RateScheduler(10, clock=clock, sleep=clock.sleep)
    sched.wait()
    clock.t += 0.35  # a 350 ms stall: the ticks due at 0.1 and 0.2 are skipped, the one due at 0.3 runs now
    sched.wait()
    assert sched.stats.missed == 2 and sched.stats.starts[1] == pytest.approx(0.35, abs=1e-4)
    sched.wait()
    assert sched.stats.starts[2] == pytest.approx(0.4, abs=1e-4)  # back on the original grid


def test_rejects_a_non_positive_rate():
    with pytest.raises(ValueError):
        RateScheduler(0)
