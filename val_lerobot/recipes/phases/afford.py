"""Phase 2: train the conditional PixelCNN p(z_t | z_0) on code pairs of the same trajectory."""

from __future__ import annotations

import logging
import math
from typing import Any

import torch

from val_lerobot import seeds
from val_lerobot.errors import UserError
from val_lerobot.policies import load_pretrained
from val_lerobot.policies.common.device import module_device, to_device
from val_lerobot.recipes import distributed
from val_lerobot.recipes.fit import fit
from val_lerobot.recipes.run import Run
from val_lerobot.recipes.phases.common import Artifacts, prior_latents

log = logging.getLogger(__name__)


VAL_PAIRS = 2048
"""Held-out (x_0, x_t) pairs the validation NLL averages over (fewer if the held-out episodes have fewer frames)."""


def _code_pair_batches(latents, rows: torch.Tensor, batch_size: int):
    """sample_batch for fit(): codes of (x_0, x_t) pairs, x_t uniform over the prior frames `rows`."""

    def sample(gen: torch.Generator) -> dict:
        return latents.pixelcnn_pairs(rows[torch.randint(len(rows), (batch_size,), generator=gen)])

    return sample


def split_episodes(latents, val_episodes: int, seed: int) -> tuple[torch.Tensor, torch.Tensor]:
    """(training rows, validation rows): the frames of all but the last `val_episodes` episodes, and up
    to VAL_PAIRS frames of those last episodes drawn once with `seed` (all of them if fewer)."""
    episodes = torch.unique(latents.episode_index)
    if val_episodes >= len(episodes):
        raise UserError(f"afford.val_episodes={val_episodes} holds out every episode of the prior data "
                        f"({len(episodes)}); expected fewer, so that some are left to train on")
    rows = torch.arange(len(latents))
    if val_episodes == 0:
        return rows, rows[:0]
    held = torch.isin(latents.episode_index, episodes[len(episodes) - val_episodes:])
    val = rows[held]
    if len(val) > VAL_PAIRS:
        val = val[torch.randperm(len(val), generator=torch.Generator().manual_seed(seed))[:VAL_PAIRS]]
    return rows[~held], val


def latent_steps(latents, chunk: int = 16_384) -> torch.Tensor:
    """(N,) distance from each frame's latent to the next frame's in the same episode; NaN on last frames."""
    n = len(latents)
    steps = torch.full((n,), float("nan"))
    for start in range(0, n - 1, chunk):
        stop = min(start + chunk, n - 1)
        steps[start:stop] = torch.linalg.vector_norm(latents.z(slice(start + 1, stop + 1)) - latents.z(slice(start, stop)), dim=1)
    last = torch.ones(n, dtype=torch.bool)
    last[:-1] = latents.episode_index[1:] != latents.episode_index[:-1]
    steps[last] = float("nan")
    return steps


def rest_frames(latents, quantile: float) -> torch.Tensor:
    """(N,) bool: frames whose latent step to the next frame is within the lowest `quantile` of all such
    steps (a scripted move's end, a pause, a grasp closing): the targets of afford.targets=rest."""
    steps = latent_steps(latents)
    known = steps[~steps.isnan()]
    if not len(known):
        raise UserError("afford.targets=rest needs prior episodes of at least 2 frames")
    sample = known[torch.randperm(len(known), generator=torch.Generator().manual_seed(0))[:1_000_000]]
    threshold = float(torch.quantile(sample, quantile))
    rest = steps <= threshold  # NaN (last frames) compares False: never a target
    log.info("afford: %d of %d prior frames are rest frames (latent step <= %.3f, the %g quantile; median step %.3f)",
             int(rest.sum()), len(rest), threshold, quantile, float(known.median()))
    return rest


def pair_nll_bits(policy, latents, rows: torch.Tensor, chunk: int = 256) -> float:
    """The PixelCNN's mean NLL of the codes of frames `rows` given their episode's first frame, in bits per code."""
    total = 0.0
    with torch.no_grad():
        for part in rows.split(chunk):
            loss, _ = policy.forward(to_device(latents.pixelcnn_pairs(part), module_device(policy)))
            total += float(loss) * len(part)
    return total / len(rows) / math.log(2)


def _validation_nll(policy, latents, rows: torch.Tensor):
    """validate for fit(): pair_nll_bits of the held-out frames `rows`."""
    return lambda: {"val_nll_bits_per_code": pair_nll_bits(policy, latents, rows)}


def phase_afford(run: Run, art: Artifacts) -> dict[str, Any]:
    """Train the conditional PixelCNN p(z_t | z_0) on code pairs of the same trajectory."""
    c = run.cfg.afford
    out = run.phase_dir("afford")
    if c.model in ("none", "ccvae"):
        return {"model": None, "note": f"afford.model={c.model}: no separate affordance model"}
    if run.cfg.represent.model != "vqvae":
        raise UserError("afford.model=pixelcnn needs represent.model=vqvae (it models VQ-VAE codes)")
    if c.path:
        art.affordance = load_pretrained(c.path, "val_pixelcnn").to(run.device)
        return {"model": c.path, "trained": False}
    from val_lerobot.policies.pixelcnn.configuration_pixelcnn import PixelCNNConfig
    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy

    vqvae_dir = run.done("represent")["model"]  # type: ignore[index]
    seeds.seed_at(run.cfg.seed, "afford", "init")  # the initial weights, from (seed, phase) alone
    policy = PixelCNNPolicy(
        PixelCNNConfig(device="cpu", vqvae_path=str(vqvae_dir), bf16=c.bf16, temperature=c.temperature,
                       channels=c.channels, num_layers=c.num_layers, conditioning=c.conditioning)
    ).to(run.device)
    with distributed.main_first():  # under accelerate launch: rank 0 builds the latent cache, the others read it
        latents = prior_latents(run, art)
    train_rows, val_rows = split_episodes(latents, c.val_episodes, run.cfg.seed)
    if c.targets == "rest":
        rest = rest_frames(latents, c.rest_quantile)
        train_rows, val_rows = train_rows[rest[train_rows]], val_rows[rest[val_rows]]
        if not len(train_rows) or (c.val_episodes and not len(val_rows)):
            raise UserError(f"afford.targets=rest: none of the {'held-out' if len(train_rows) else 'training'} "
                            f"frames is a rest frame (afford.rest_quantile={c.rest_quantile}); raise the quantile")
    if c.val_episodes:
        log.info("afford: %d of %d prior frames train; %d frames of the last %d episodes validate",
                 len(train_rows), len(latents), len(val_rows), c.val_episodes)
    last = fit(
        policy,
        _code_pair_batches(latents, train_rows, c.batch_size),
        steps=c.steps,
        lr=c.lr,
        out_dir=out,
        seed=seeds.stream(run.cfg.seed, "afford.sampling"),
        checkpoint_every=run.cfg.checkpoint_every,
        desc="afford (pixelcnn)",
        validate=_validation_nll(policy, latents, val_rows) if c.val_episodes else None,
    )
    policy.eval()
    if distributed.is_main():
        policy.save_pretrained(out / "model")
    art.affordance = policy
    return {"model": str(out / "model"), "trained": True, "final": last}
