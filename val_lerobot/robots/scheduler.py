"""A drift-free fixed-rate scheduler: tick k is due at t0 + k / fps (time.perf_counter deadlines).

Sleeping "one period minus the work" accumulates every late wake-up; aiming at absolute
deadlines does not. A tick that overruns by more than a whole period skips the missed
deadlines (counted in `missed`) instead of bursting to catch up.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

SPIN_S = 0.0015
"""Sleep until this close to a deadline, then spin: time.sleep wakes up late by up to ~1 ms."""


@dataclass
class TimingStats:
    """Tick start times of one run, and what they say about rate and jitter."""

    fps: float
    starts: list[float] = field(default_factory=list)
    work_s: list[float] = field(default_factory=list)
    write_s: list[float] = field(default_factory=list)
    """Per tick, seconds spent turning the observation into a dataset frame and buffering it."""
    view_s: list[float] = field(default_factory=list)
    """Per tick, seconds spent logging the frame to the live view (rerun)."""
    missed: int = 0

    @property
    def intervals(self) -> np.ndarray:
        return np.diff(np.asarray(self.starts))

    def summary(self) -> dict[str, float]:
        period = 1.0 / self.fps
        iv = self.intervals
        if iv.size == 0:
            return {"fps_target": self.fps, "ticks": len(self.starts), "missed": self.missed}
        return {
            "fps_target": self.fps,
            "fps_achieved": float(1.0 / iv.mean()),
            "ticks": len(self.starts),
            "missed": self.missed,
            "interval_mean_ms": float(iv.mean() * 1e3),
            "jitter_std_pct": float(iv.std() / period * 100.0),
            "jitter_max_pct": float(np.abs(iv - period).max() / period * 100.0),
            "work_mean_ms": float(np.mean(self.work_s) * 1e3) if self.work_s else 0.0,
            "work_mean_pct": float(np.mean(self.work_s) / period * 100.0) if self.work_s else 0.0,
            "write_mean_ms": float(np.mean(self.write_s) * 1e3) if self.write_s else 0.0,
            "write_mean_pct": float(np.mean(self.write_s) / period * 100.0) if self.write_s else 0.0,
            "view_mean_ms": float(np.mean(self.view_s) * 1e3) if self.view_s else 0.0,
            "view_mean_pct": float(np.mean(self.view_s) / period * 100.0) if self.view_s else 0.0,
        }


class RateScheduler:
    """Call `wait()` before each tick's work and `done()` after it."""

    def __init__(self, fps: float, clock=time.perf_counter, sleep=time.sleep) -> None:
        if fps <= 0:
            raise ValueError(f"fps must be > 0, got {fps}")
        self.period = 1.0 / fps
        self._clock = clock
        self._sleep = sleep
        self._t0: float | None = None
        self._k = 0
        self._tick_start = 0.0
        self.stats = TimingStats(fps=fps)

    def wait(self) -> float:
        """Block until the next deadline; returns the time since the first tick (the frame time)."""
        now = self._clock()
        if self._t0 is None:
            self._t0 = now
        else:
            self._k += 1
            deadline = self._t0 + self._k * self.period
            if now > deadline + self.period:  # overran by more than a period: skip missed ticks
                behind = int((now - deadline) // self.period)
                self._k += behind
                self.stats.missed += behind
                deadline = self._t0 + self._k * self.period
            remaining = deadline - now
            if remaining > SPIN_S:
                self._sleep(remaining - SPIN_S)
            while self._clock() < deadline:
                pass
            now = self._clock()
        self._tick_start = now
        self.stats.starts.append(now)
        return now - self._t0

    def done(self) -> None:
        """Mark the end of this tick's work (for the work-time statistics)."""
        self.stats.work_s.append(self._clock() - self._tick_start)
