"""Phase 2: train the conditional PixelCNN p(z_t | z_0) on code pairs of the same trajectory."""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
import torch

from val_lerobot import constants as K
from val_lerobot.errors import UserError
from val_lerobot.recipes.fit import fit
from val_lerobot.recipes.run import Run
from val_lerobot.recipes.phases.common import Artifacts, load_pretrained, prior_codes, prior_frames

log = logging.getLogger(__name__)


def _code_pair_batches(codes: np.ndarray, starts: np.ndarray, batch_size: int):
    data = torch.from_numpy(codes.astype(np.int64))
    first = torch.from_numpy(starts)

    def sample(gen: torch.Generator) -> dict:
        t = torch.randint(len(data), (batch_size,), generator=gen)
        return {K.LATENT_CODES_0: data[first[t]], K.LATENT_CODES_T: data[t]}

    return sample


def phase_afford(run: Run, art: Artifacts) -> dict[str, Any]:
    """Train the conditional PixelCNN p(z_t | z_0) on code pairs of the same trajectory."""
    c = run.cfg.afford
    out = run.phase_dir("afford")
    if c.model in ("none", "ccvae"):
        return {"model": None, "note": f"afford.model={c.model}: no separate affordance model"}
    if run.cfg.represent.model != "vqvae":
        raise UserError("afford.model=pixelcnn needs represent.model=vqvae (it models VQ-VAE codes)")
    if c.path:
        art.affordance = load_pretrained(c.path, "val_pixelcnn")
        return {"model": c.path, "trained": False}
    from val_lerobot.policies.pixelcnn.configuration_pixelcnn import PixelCNNConfig
    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy

    vqvae_dir = run.done("represent")["model"]  # type: ignore[index]
    policy = PixelCNNPolicy(
        PixelCNNConfig(device="cpu", vqvae_path=str(vqvae_dir), bf16=c.bf16, temperature=c.temperature,
                       channels=c.channels, num_layers=c.num_layers)
    )
    codes = prior_codes(run, art)
    frames = prior_frames(run, art)
    last = fit(
        policy,
        _code_pair_batches(codes, frames.episode_starts, c.batch_size),
        steps=c.steps,
        lr=c.lr,
        out_dir=out,
        seed=run.cfg.seed + 1,
        checkpoint_every=run.cfg.checkpoint_every,
        desc="afford (pixelcnn)",
    )
    policy.eval()
    policy.save_pretrained(out / "model")
    art.affordance = policy
    return {"model": str(out / "model"), "trained": True, "final": last}
