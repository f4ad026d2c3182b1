"""Run a table's jobs a few at a time, each as soon as the jobs it needs have finished.

The headline's runs form a small graph: the CCRIG offline runs need only the CVAE, VAL's need the
VQ-VAE (and PixelCNN) job, each practice run needs its seed's offline policy. Running it stage by
stage leaves a slot idle whenever a stage's jobs are uneven (the CVAE trains in a third of the
VQ-VAE + PixelCNN job's time); here a freed slot takes the first job, in the order given, whose
needs are met.
"""

from __future__ import annotations

import time
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from typing import Callable


@dataclass
class Job:
    """One unit of work: `fn()` runs once every job named in `after` has finished."""

    name: str
    fn: Callable[[], object]
    after: tuple[str, ...] = ()


@dataclass
class Timing:
    """When a job ran, in seconds since the schedule started."""

    start: float
    end: float = field(default=float("nan"))

    @property
    def seconds(self) -> float:
        return self.end - self.start


def run_jobs(jobs: list[Job], slots: int) -> dict[str, Timing]:
    """Run `jobs` at most `slots` at a time, each when its `after` jobs are done, the first ready one in
    list order first. A job's error stops new starts; the running ones finish, then the first error is
    raised. Needs naming no job in the list are an error (a typo would otherwise wait forever)."""
    names = [j.name for j in jobs]
    if len(set(names)) != len(names):
        raise ValueError(f"job names repeat: {sorted({n for n in names if names.count(n) > 1})}")
    unknown = {a for j in jobs for a in j.after} - set(names)
    if unknown:
        raise ValueError(f"jobs wait for jobs not in the schedule: {sorted(unknown)}")
    if slots < 1:
        raise ValueError(f"slots={slots}: expected >= 1")
    t0 = time.perf_counter()
    pending, done, timings = list(jobs), set(), {}
    running: dict[Future, Job] = {}
    error: BaseException | None = None
    with ThreadPoolExecutor(slots) as pool:
        while pending or running:
            while error is None and len(running) < slots:
                ready = next((j for j in pending if set(j.after) <= done), None)
                if ready is None:
                    break
                pending.remove(ready)
                timings[ready.name] = Timing(time.perf_counter() - t0)
                running[pool.submit(ready.fn)] = ready
            if not running:
                if error is None:  # nothing runs and nothing can start: the needs form a cycle
                    raise ValueError(f"jobs wait for each other: {sorted(j.name for j in pending)}")
                break
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                job = running.pop(future)
                timings[job.name].end = time.perf_counter() - t0
                if future.exception() is not None:
                    error = error or future.exception()
                else:
                    done.add(job.name)
    if error is not None:
        raise error
    return timings


def span(timings: dict[str, Timing], prefix: str) -> float:
    """Wall seconds from the first start to the last end of the jobs whose names start with `prefix`
    (0 if none ran)."""
    group = [t for name, t in timings.items() if name.startswith(prefix)]
    return max(t.end for t in group) - min(t.start for t in group) if group else 0.0
