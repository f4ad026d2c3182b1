"""Multi-process training goes through accelerate, as LeRobot's own: `accelerate launch` with two
CPU processes runs lerobot-train on val_vqvae, both ranks step together, and the checkpoint reloads.

`--multi_gpu --num_processes 2` is the launcher that starts two ranks (torchrun underneath);
with `--policy.device=cpu` LeRobot builds `Accelerator(cpu=True)`, which then runs DDP over gloo on
the CPU. accelerate's own `--cpu` flag starts a single process (its simple launcher) whatever
`--num_processes` says (accelerate 1.16)."""

from __future__ import annotations

import os
import subprocess
import sys

import torch

from val_lerobot.constants import OBS_IMAGE


def test_two_cpu_processes_train_val_vqvae_under_accelerate(tiny_dataset, tmp_path):
    out = tmp_path / "run"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    cmd = [sys.executable, "-m", "accelerate.commands.launch", "--multi_gpu", "--num_processes", "2", "--num_machines", "1",
           "--mixed_precision", "no", "--dynamo_backend", "no", "-m", "lerobot.scripts.lerobot_train",
           "--policy.discover_packages_path=val_lerobot.policies", "--policy.type=val_vqvae", "--policy.device=cpu",
           "--policy.push_to_hub=false", "--policy.first_channels=16", "--policy.hidden_channels=32",
           "--policy.residual_channels=16", "--dataset.repo_id=val-test/models", f"--dataset.root={tiny_dataset}",
           "--steps=3", "--batch_size=4", "--num_workers=0", "--save_freq=3", "--log_freq=1", "--wandb.enable=false",
           f"--output_dir={out}"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    log = r.stdout + r.stderr
    assert r.returncode == 0, log[-4000:]
    assert "Effective batch size: 4 x 2 = 8" in log  # two ranks, one optimizer step each per global step

    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    policy = VQVAEPolicy.from_pretrained(out / "checkpoints" / "last" / "pretrained_model")
    x = torch.rand(2, 3, 48, 48)
    assert policy.encode(x).shape == (2, 720) and policy.config.image_key == OBS_IMAGE
