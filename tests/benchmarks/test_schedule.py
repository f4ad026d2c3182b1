"""benchmarks/headline/schedule.py: the headline's runs start as soon as what they need is done."""

import sys
import threading
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks" / "headline"))
from schedule import Job, run_jobs, span  # noqa: E402

# Wall-clock timing (threads, real-time episodes): one xdist worker runs this group, one test at a time.
pytestmark = pytest.mark.xdist_group("realtime")


def _recorder():
    order, lock = [], threading.Lock()

    def job(name, seconds=0.0, fail=False):
        def fn():
            with lock:
                order.append(("start", name))
            time.sleep(seconds)
            with lock:
                order.append(("end", name))
            if fail:
                raise RuntimeError(f"{name} failed")
        return fn

    return order, job


def test_a_freed_slot_takes_the_first_job_whose_needs_are_met():
    order, job = _recorder()
    # The long model takes 1 s, the short chain ~0.4 s: 0.6 s of room for threads that start late when the
    # machine is loaded (the order asserted does not depend on it), and a span that differs from the sum.
    jobs = [Job("models/long", job("models/long", 1.0)), Job("models/short", job("models/short", 0.3)),
            Job("offline/a", job("offline/a", 0.05), after=("models/long",)),
            Job("offline/b", job("offline/b", 0.05), after=("models/short",)),
            Job("online/b", job("online/b", 0.05), after=("offline/b",))]
    timings = run_jobs(jobs, slots=2)
    starts = [n for kind, n in order if kind == "start"]
    # offline/b and online/b run in the slot the short model freed, while the long one still trains
    assert starts.index("online/b") < starts.index("offline/a")
    assert order.index(("end", "offline/b")) < order.index(("start", "online/b"))
    assert order.index(("end", "models/long")) < order.index(("start", "offline/a"))
    assert timings["online/b"].end < timings["models/long"].end
    assert span(timings, "models/") == pytest.approx(timings["models/long"].end - timings["models/long"].start, abs=0.15)
    assert span(timings, "nothing/") == 0.0


def test_never_more_than_the_slots_at_once():
    live, peak, lock = [0], [0], threading.Lock()

    def fn():
        with lock:
            live[0] += 1
            peak[0] = max(peak[0], live[0])
        time.sleep(0.02)
        with lock:
            live[0] -= 1

    run_jobs([Job(f"j{i}", fn) for i in range(7)], slots=3)
    assert peak[0] == 3


def test_an_error_stops_new_starts_lets_running_jobs_end_and_is_raised():
    order, job = _recorder()
    jobs = [Job("a", job("a", 0.0, fail=True)), Job("b", job("b", 0.2)), Job("c", job("c")), Job("d", job("d"), after=("a",))]
    with pytest.raises(RuntimeError, match="a failed"):
        run_jobs(jobs, slots=2)
    assert ("end", "b") in order  # the running job was let finish
    assert ("start", "c") not in order and ("start", "d") not in order


def test_a_bad_graph_is_refused_before_anything_runs():
    order, job = _recorder()
    with pytest.raises(ValueError, match="not in the schedule: \\['offline/vla-seed0'\\]"):
        run_jobs([Job("x", job("x")), Job("y", job("y"), after=("offline/vla-seed0",))], slots=2)
    with pytest.raises(ValueError, match="wait for each other"):
        run_jobs([Job("p", job("p"), after=("q",)), Job("q", job("q"), after=("p",))], slots=2)
    with pytest.raises(ValueError, match="repeat"):
        run_jobs([Job("x", job("x")), Job("x", job("x"))], slots=1)
    assert order == []
