"""A run killed at every phase boundary and in the middle of every training phase, rerun each time,
ends bit for bit where an uninterrupted run ends (sha256 of every model and of the evaluation).

The kill is simulated in-process for speed: a BaseException raised right after a phase's DONE.json or
a checkpoint is written (what is on disk then is what a SIGKILL at that moment leaves); each rerun
starts a fresh `run_recipe`, which loads the finished phases from disk as a new process does.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from val_lerobot.options import parse_args  # noqa: F401  (imported first: the recipe parser uses it)
from val_lerobot.recipes import checkpoint as ckpt_mod
from val_lerobot.recipes.registry import load_recipe
from val_lerobot.recipes.run import Run

ARGS = ["recipe=smoke", "seed=5", "represent.steps=4", "afford.steps=4", "offline.steps=6", "online.env_steps=18",
        "checkpoint_every=2", "threads=1", "tracking.backend=none"]
KILLS = ["collect:done", "represent:mid", "represent:renames", "represent:done", "afford:mid", "afford:done", "offline:mid",
         "offline:done", "online:mid", "online:done"]
"""In run order: each rerun goes on to the next kill point. '<phase>:renames' dies between the two renames of
a checkpoint (the previous one moved to checkpoint.old, the new one not yet in place)."""


class Killed(BaseException):
    """Stands for SIGKILL: nothing after it runs in the phase."""


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def outputs(run_dir: Path) -> dict[str, str]:
    out = {p: _sha(run_dir / p / "model" / "model.safetensors") for p in ("represent", "afford", "offline", "online")}
    res = json.loads((run_dir / "evaluate" / "results.json").read_text())
    out["evaluate"] = hashlib.sha256(json.dumps(res["policies"], sort_keys=True).encode()).hexdigest()
    return out


def train(run_dir: Path) -> None:
    from val_lerobot.recipes.runner import run_recipe

    run_recipe(load_recipe([*ARGS, f"run_dir={run_dir}"]))


@pytest.fixture
def kill_at(monkeypatch):
    """kill_at(point): the next run raises Killed at `point` ('<phase>:done' or '<phase>:mid')."""
    target: dict[str, str | None] = {"point": None}
    mark_done, save = Run.mark_done, ckpt_mod.save_checkpoint

    def mark_done_then_die(self, phase, summary):
        mark_done(self, phase, summary)
        if target["point"] == f"{phase}:done":
            target["point"] = None
            raise Killed(phase)

    def save_then_die(folder, policy, state):
        result = save(folder, policy, state)
        if target["point"] == f"{Path(folder).parent.name}:mid":
            target["point"] = None
            raise Killed(folder)
        return result

    replace = ckpt_mod.os.replace

    def replace_or_die(src, dst):
        src, dst = Path(src), Path(dst)
        if (target["point"] == f"{dst.parent.name}:renames" and src.name.endswith(".tmp")
                and dst.with_name(dst.name + ".old").exists()):
            target["point"] = None
            raise Killed(dst)
        return replace(src, dst)

    monkeypatch.setattr(ckpt_mod.os, "replace", replace_or_die)
    monkeypatch.setattr(Run, "mark_done", mark_done_then_die)
    monkeypatch.setattr(ckpt_mod, "save_checkpoint", save_then_die)

    def arm(point):
        target["point"] = point

    arm.pending = lambda: target["point"]
    return arm


def test_killed_at_every_phase_boundary_and_mid_phase_resumes_bit_identically(tmp_path, kill_at):
    ref, killed = tmp_path / "ref", tmp_path / "killed"
    train(ref)
    expected = outputs(ref)
    for point in KILLS:
        kill_at(point)
        with pytest.raises(Killed):
            train(killed)
        assert kill_at.pending() is None, f"the run never reached {point}"
        if point.endswith(":renames"):  # only the previous checkpoint is complete: the rerun resumes from it
            phase_dir = killed / point.split(":")[0]
            assert not (phase_dir / "checkpoint").exists() and (phase_dir / "checkpoint.old" / "state.pt").is_file()
    train(killed)
    assert outputs(killed) == expected
