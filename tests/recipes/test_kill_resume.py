"""SIGKILL a val-train run at two moments (mid offline training, mid online practice); rerunning the
same command each time resumes, and the run ends with exactly the models and evaluation results
of an uninterrupted run with the same seed. The killed run is given the uninterrupted run's phases
before its first kill point (the same models, bit for bit: tests/recipes/test_kill_every_phase.py kills
inside those too), so each test trains only what its kills interrupt. Each killed run is a process of its
own, SIGKILLed: val-train's main() forked from the session's forkserver, which has imported val-train
already (val_lerobot/testing/forked_cli.py), so it skips only the interpreter's start-up imports. The
uninterrupted run and the last rerun are main() in the test's own process, which resumes from disk as a
new process does. Their results are equal bit for bit, so none depends on what ran before it in its process."""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

from safetensors.torch import load_file

from val_lerobot.testing import forked_cli

ARGS = ["recipe=smoke", "seed=3", "offline.steps=40", "online.env_steps=36", "checkpoint_every=2", "threads=1"]


def command(run_dir: Path) -> list[str]:
    return [*ARGS, f"run_dir={run_dir}"]


def kill_when(args: list[str], ready, timeout: float = 300) -> None:
    """Start `val-train args` in a process of its own and SIGKILL it as soon as `ready()` holds."""
    proc = forked_cli.start("train", args)
    deadline = time.monotonic() + timeout
    try:
        while not ready() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        assert proc.poll() is None, "the run finished before the kill point"
        os.kill(proc.pid, signal.SIGKILL)
        assert proc.wait(30) == -signal.SIGKILL
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def weights(path: Path) -> dict:
    return load_file(path / "model" / "model.safetensors")


def in_process_to_end(in_process, *args: str):
    r = in_process("train")(*args)
    assert r.returncode == 0, r.stderr[-3000:]
    return r


def test_sigkill_twice_then_rerun_equals_uninterrupted(tmp_path, smoke_prior, copy_finished_phases, in_process):
    ref, killed = smoke_prior(3, tmp_path / "ref"), smoke_prior(3, tmp_path / "killed")  # the same prior data
    in_process_to_end(in_process, *ARGS, f"run_dir={ref}")
    copy_finished_phases(ref, killed, ("represent", "afford"))  # the same models: the first kill is mid-offline

    kill_when(command(killed), lambda: (killed / "offline" / "checkpoint").is_dir())
    assert not (killed / "offline" / "DONE.json").exists()
    metrics = killed / "online" / "metrics.jsonl"
    kill_when(command(killed), lambda: metrics.is_file() and len(metrics.read_text().splitlines()) >= 2)
    assert (killed / "offline" / "DONE.json").exists() and not (killed / "online" / "DONE.json").exists()
    r = in_process_to_end(in_process, *ARGS, f"run_dir={killed}")
    assert "online: resuming after episode" in r.stderr

    for phase in ("offline", "online"):  # the phases the killed run trained itself, through its two kills
        a, b = weights(ref / phase), weights(killed / phase)
        assert a.keys() == b.keys()
        for k in a:
            assert (a[k] == b[k]).all(), f"{phase}: {k} differs from the uninterrupted run"
    res_a = json.loads((ref / "evaluate" / "results.json").read_text())
    res_b = json.loads((killed / "evaluate" / "results.json").read_text())
    assert res_a["policies"] == res_b["policies"]
    from val_lerobot.recipes.report import learning_curve

    assert learning_curve(ref) == learning_curve(killed) and len(learning_curve(ref)) >= 3
    for phase, key in (("offline", "step"), ("online", "env_steps")):  # no row twice after the resumes
        steps = [[json.loads(line)[key] for line in (d / phase / "metrics.jsonl").read_text().splitlines()]
                 for d in (ref, killed)]
        assert steps[0] == steps[1], phase


def test_parallel_rollout_workers_resume_exactly(tmp_path, smoke_prior, copy_finished_phases, in_process):
    """online.workers=2: rounds of two episodes from two env processes; a kill mid-practice and a
    rerun end equal to an uninterrupted run (episodes are seeded by index, not by process). Missed goals are
    dropped from the buffer, so the resumed run must rebuild it by the same rule, and each episode starts the
    hand at its own offset from home, drawn in the worker that runs it. Practice
    is behaviour cloning without critics (online.policy.critic=false), so the critics stay the offline phase's."""
    extra = ["online.workers=2", "skip=evaluate", "online.missed_goals=drop", "offline.reward.epsilon=0.01",
             "sim.start_noise=0.02", "online.policy.critic=false"]
    ref, killed = smoke_prior(3, tmp_path / "ref"), smoke_prior(3, tmp_path / "killed")

    def cmd(d):  # 24 env steps: 4 episodes of 6 in rounds of 2, killed after the first round
        return [a.replace("online.env_steps=36", "online.env_steps=24") for a in command(d)] + extra

    r = in_process_to_end(in_process, *cmd(ref))
    assert "2 rollout worker processes" in r.stderr
    assert "practice by behaviour cloning without critics" in r.stderr
    copy_finished_phases(ref, killed, ("represent", "afford", "offline"))  # the same models: the kill is mid-practice
    metrics = killed / "online" / "metrics.jsonl"
    kill_when(cmd(killed), lambda: metrics.is_file() and len(metrics.read_text().splitlines()) >= 2)
    in_process_to_end(in_process, *cmd(killed))
    a, b = weights(ref / "online"), weights(killed / "online")
    assert all((a[k] == b[k]).all() for k in a)
    offline = weights(ref / "offline")
    critics = [k for k in a if k.startswith(("q.", "q_target."))]
    assert critics and all((a[k] == offline[k]).all() for k in critics)
    assert not all((a[k] == offline[k]).all() for k in a if k.startswith("pi."))
    rows = [json.loads(line) for line in (ref / "online" / "metrics.jsonl").read_text().splitlines()]
    assert len(rows) == 4 and rows[-1]["env_steps"] == 24  # 4 episodes of 6 steps, in rounds of 2
    assert not all(r["goal_reached_on_the_way"] for r in rows)  # some episodes were left out of the buffer
