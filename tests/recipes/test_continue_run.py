"""Raising offline.steps on a finished run continues it: the offline phase trains on from its last
checkpoint, the evaluation made from the shorter policy is set aside and runs again, and the run
ends as one given the longer training from the start."""

from __future__ import annotations

import json
from pathlib import Path

from safetensors.torch import load_file

ARGS = ["recipe=smoke", "seed=3", "checkpoint_every=2", "threads=1", "skip=online"]


def test_raising_offline_steps_continues_a_finished_run_to_the_longer_runs_result(tmp_path, smoke_prior, in_process):
    main = in_process("train")  # val-train's main() in this process, its log on stderr: each run in a fresh Run

    def val_train(run_dir: Path, *extra: str):
        r = main(*ARGS, f"run_dir={run_dir}", *extra)
        assert r.returncode == 0, r.stderr[-3000:]
        return r

    ref, grown = smoke_prior(3, tmp_path / "ref"), smoke_prior(3, tmp_path / "grown")  # collect done, same data
    val_train(ref, "offline.steps=8")
    val_train(grown, "offline.steps=4")
    short = load_file(grown / "offline" / "model" / "model.safetensors")
    r = val_train(grown, "offline.steps=8")
    assert "offline.steps 4 -> 8" in r.stderr and "resuming at update 4" in r.stderr
    assert r.stderr.count("already done, skipping") == 3  # collect, represent, afford

    a, b = load_file(ref / "offline" / "model" / "model.safetensors"), load_file(grown / "offline" / "model" / "model.safetensors")
    assert a.keys() == b.keys() and all((a[k] == b[k]).all() for k in a)
    assert any(not (short[k] == b[k]).all() for k in short)  # it did train on
    assert json.loads((grown / "offline" / "DONE.json").read_text())["updates"] == 8
    results = [json.loads((d / "evaluate" / "results.json").read_text())["policies"] for d in (ref, grown)]
    assert results[0] == results[1]
    [aside] = (grown / "superseded").iterdir()
    assert (aside / "evaluate" / "results.json").is_file()  # the 4-update policy's evaluation, kept
