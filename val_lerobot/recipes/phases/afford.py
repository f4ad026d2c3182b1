"""Phase 2: train the conditional PixelCNN p(z_t | z_0) on code pairs of the same trajectory."""

from __future__ import annotations

import logging
from typing import Any

import torch

from val_lerobot.errors import UserError
from val_lerobot.recipes.fit import fit
from val_lerobot.recipes.run import Run
from val_lerobot.recipes.phases.common import Artifacts, load_pretrained, prior_latents

log = logging.getLogger(__name__)


def _code_pair_batches(latents, batch_size: int):
    """sample_batch for fit(): codes of (x_0, x_t) pairs, x_t uniform over the prior frames."""

    def sample(gen: torch.Generator) -> dict:
        return latents.pixelcnn_pairs(torch.randint(len(latents), (batch_size,), generator=gen))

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
                       channels=c.channels, num_layers=c.num_layers, conditioning=c.conditioning)
    )
    latents = prior_latents(run, art)
    last = fit(
        policy,
        _code_pair_batches(latents, c.batch_size),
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
