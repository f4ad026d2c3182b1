"""val-train under `accelerate launch` with two CPU processes (gloo): both ranks train the represent and
afford phases data-parallel, rank 0 alone writes the run, and its models load and sample."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import torch


def test_two_processes_train_represent_and_afford_and_rank_0_writes_once(tmp_path):
    run_dir = tmp_path / "run"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    cmd = [sys.executable, "-m", "accelerate.commands.launch", "--multi_gpu", "--num_processes", "2",
           "--num_machines", "1", "--mixed_precision", "no", "--dynamo_backend", "no",
           "-m", "val_lerobot.cli.train", "recipe=smoke", f"run_dir={run_dir}", "device=cpu",
           "data.num_episodes=2", "skip=offline,online,evaluate"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    log = r.stdout + r.stderr
    assert r.returncode == 0, log[-4000:]
    for phase, desc, steps in (("represent", "represent (vqvae)", 3), ("afford", "afford (pixelcnn)", 2)):
        for rank in (0, 1):  # both ranks stepped through the phase's training loop under DDP
            assert f"{desc}: data-parallel, rank {rank} of 2" in log, (phase, rank)
        assert f"phase {phase}: rank 1 of 2 joins" in log
        rows = [json.loads(line) for line in (run_dir / phase / "metrics.jsonl").read_text().splitlines()]
        assert [row["step"] for row in rows if "steps_per_s" in row] == [steps]  # one writer: no row twice
        assert json.loads((run_dir / phase / "DONE.json").read_text())["trained"] is True
    assert log.count("val-train: done") == 1  # rank 0 reports; rank 1 ends quietly after afford

    from val_lerobot.policies import load_pretrained

    vqvae = load_pretrained(str(run_dir / "represent" / "model"), "val_vqvae")
    pixelcnn = load_pretrained(str(run_dir / "afford" / "model"), "val_pixelcnn")
    goals = pixelcnn.sample_goals(torch.rand(1, 3, 48, 48), num_samples=2, seed=0)["z"]
    assert goals.shape == (2, vqvae.config.latent_dim) and torch.isfinite(goals).all()
