"""A full disk (ENOSPC, simulated) while val-train writes a checkpoint: one line naming the path and the
space needed, no checkpoint.tmp left, and the rerun resumes to the models of an uninterrupted run."""

from __future__ import annotations

import errno
import hashlib

import torch

from val_lerobot.cli.train import main as train_main
from val_lerobot.recipes import checkpoint as ckpt_mod

ARGS = ["recipe=smoke", "seed=2", "afford.steps=4", "checkpoint_every=2", "threads=1", "skip=online,evaluate"]


def _sha(run_dir, phase):
    return hashlib.sha256((run_dir / phase / "model" / "model.safetensors").read_bytes()).hexdigest()


def test_a_full_disk_while_checkpointing_is_one_line_and_the_rerun_resumes(tmp_path, monkeypatch, capsys, smoke_prior):
    ref, run = smoke_prior(2, tmp_path / "ref"), smoke_prior(2, tmp_path / "run")  # collect done, same data
    assert train_main([*ARGS, f"run_dir={ref}"]) == 0
    capsys.readouterr()

    real_save = torch.save

    def save_until_full(obj, where, *a, **kw):
        if "afford" in str(where):
            with open(where, "wb") as f:
                f.write(b"\0" * 64)  # partly written, then the disk is full
            raise OSError(errno.ENOSPC, "No space left on device", str(where))
        return real_save(obj, where, *a, **kw)

    monkeypatch.setattr(ckpt_mod.torch, "save", save_until_full)
    code = train_main([*ARGS, f"run_dir={run}"])
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("val-train: error:")]
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, err[-3000:]
    assert "no space left on the device writing" in lines[0] and "afford/checkpoint.tmp" in lines[0]
    assert "more needed" in lines[0]
    assert not (run / "afford" / "checkpoint.tmp").exists() and not (run / "afford" / "DONE.json").exists()
    assert (run / "represent" / "DONE.json").is_file()

    monkeypatch.setattr(ckpt_mod.torch, "save", real_save)
    assert train_main([*ARGS, f"run_dir={run}"]) == 0
    for phase in ("represent", "afford", "offline"):
        assert _sha(run, phase) == _sha(ref, phase), phase
