"""Phase 1: train the image representation (VQ-VAE, or the CVAE of the CCRIG baseline)."""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
import torch

from val_lerobot import constants as K
from val_lerobot import seeds
from val_lerobot.recipes import distributed
from val_lerobot.recipes.fit import fit
from val_lerobot.recipes.run import Run
from val_lerobot.policies import load_pretrained
from val_lerobot.recipes.phases.common import Artifacts, prior_frames

log = logging.getLogger(__name__)


def _image_batches(images: np.ndarray, batch_size: int, device: torch.device | str = "cpu"):
    """sample_batch for fit(): random frames as float (B, 3, H, W) in [0, 1], on `device`. The uint8
    frames move there once (on the CPU: shared memory, no copy); only each batch's indices travel."""
    data = torch.from_numpy(images).to(device)  # (N, H, W, 3) uint8

    def sample(gen: torch.Generator) -> dict:
        idx = torch.randint(len(data), (batch_size,), generator=gen).to(data.device)
        return {K.OBS_IMAGE: data[idx].permute(0, 3, 1, 2).float().div_(255.0)}

    return sample


def _pair_batches(images: np.ndarray, starts: np.ndarray, batch_size: int, device: torch.device | str = "cpu"):
    """sample_batch for fit(): (x_0, x_t) pairs of the same episode as (B, 2, 3, H, W), on `device`."""
    data = torch.from_numpy(images).to(device)
    first = torch.from_numpy(starts).to(device)

    def sample(gen: torch.Generator) -> dict:
        t = torch.randint(len(data), (batch_size,), generator=gen).to(data.device)
        pair = torch.stack([data[first[t]], data[t]], dim=1)  # (B, 2, H, W, 3)
        return {K.OBS_IMAGE: pair.permute(0, 1, 4, 2, 3).float().div_(255.0)}

    return sample



def phase_represent(run: Run, art: Artifacts) -> dict[str, Any]:
    """Train the VQ-VAE (or the CVAE of the CCRIG baseline) on every prior frame."""
    c = run.cfg.represent
    out = run.phase_dir("represent")
    model_type = {"vqvae": "val_vqvae", "ccvae": "val_ccvae"}[c.model]
    if c.path:
        art.representation = load_pretrained(c.path, model_type).to(run.device)
        return {"model": c.path, "trained": False}
    frames = prior_frames(run, art)
    size = run.cfg.data.image_size
    seeds.seed_at(run.cfg.seed, "represent", "init")  # the initial weights, from (seed, phase) alone
    if c.model == "vqvae":
        from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
        from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

        policy = VQVAEPolicy(
            VQVAEConfig(device="cpu", image_size=size, bf16=c.bf16, first_channels=c.first_channels,
                        hidden_channels=c.hidden_channels)
        ).to(run.device)
        sample = _image_batches(frames.images, c.batch_size, run.device)
    else:
        from val_lerobot.policies.ccvae.configuration_ccvae import CCVAEConfig
        from val_lerobot.policies.ccvae.modeling_ccvae import CCVAEPolicy

        policy = CCVAEPolicy(CCVAEConfig(device="cpu", image_size=size, bf16=c.bf16)).to(run.device)
        sample = _pair_batches(frames.images, frames.episode_starts, c.batch_size, run.device)
    last = fit(
        policy,
        sample,
        steps=c.steps,
        lr=c.lr,
        out_dir=out,
        seed=run.cfg.seed,
        checkpoint_every=run.cfg.checkpoint_every,
        desc=f"represent ({c.model})",
    )
    policy.eval()
    if distributed.is_main():  # under accelerate launch: rank 0 writes (recipes/distributed.py)
        policy.save_pretrained(out / "model")
    art.representation = policy
    return {"model": str(out / "model"), "trained": True, "final": last, "frames": len(frames)}
