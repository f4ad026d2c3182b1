"""Phase 3: goal-conditioned AWAC on the prior data's latent transitions, with relabelling."""

from __future__ import annotations

import dataclasses
import logging
from pathlib import Path
from typing import Any

import numpy as np
import torch
from safetensors.torch import load_file, save_file
from tqdm.auto import tqdm

from val_lerobot import constants as K
from val_lerobot import seeds
from val_lerobot.errors import UserError
from val_lerobot.policies import load_pretrained
from val_lerobot.recipes.checkpoint import checkpoint, find_checkpoint, load_training_state, resume, training_generators
from val_lerobot.recipes.phases.common import (
    Artifacts,
    affordance_model,
    latent_space,
    prior_frames,
    prior_latents,
)
from val_lerobot.recipes.run import Run
from val_lerobot.recipes.tracking import drop_rows_after, record
from val_lerobot.rl.goal_pool import GoalPool, presample
from val_lerobot.rl.relabel import TransitionSampler
from val_lerobot.rl.replay_buffer import LatentReplayBuffer
from val_lerobot.rl.reward import consecutive_distance
from val_lerobot.rl.update import AWACUpdater, run_updates

log = logging.getLogger(__name__)

PRIOR_GOALS_PER_EPISODE = 4
"""Affordance goals presampled per prior episode's first frame for offline relabelling."""


def prior_z(run: Run, art: Artifacts) -> torch.Tensor:
    """z (N, D) of every prior frame, on the CPU: the codebook vectors of its cached code indices (VAL), or
    the CVAE latent of each frame given its episode's first frame (CCRIG)."""
    if art.z is None:
        if run.cfg.represent.model == "ccvae":  # encoded once per prior and CVAE, beside the prior (as the codes)
            from val_lerobot.datasets.latent_cache import cached_z

            space, frames = latent_space(run, art), prior_frames(run, art)
            art.z = cached_z(art.prior_root, f"cvae-z-{space.ccvae.encoder_hash()[:16]}", len(frames),
                             lambda: _cvae_z(space, frames))
        else:
            art.z = prior_latents(run, art).z()
    return art.z


def reward_epsilon(run: Run, art: Artifacts) -> float:
    """The reward's eps: offline.epsilon, or (offline.epsilon_scale > 0) that many times the median
    latent distance between consecutive prior frames, measured on this run's representation."""
    c = run.cfg.offline
    if c.epsilon_scale <= 0:
        return c.reward.epsilon
    if art.epsilon is None:
        frames = prior_frames(run, art)
        step = consecutive_distance(prior_z(run, art), torch.from_numpy(frames.episode_index))
        if not step > 0:
            raise UserError(f"offline.epsilon_scale={c.epsilon_scale:g} scales the median latent distance between "
                            f"consecutive prior frames, but it is {step:g} in these {run.cfg.represent.model} latents "
                            "(the representation maps neighbouring frames to the same latent: train it longer), so "
                            "eps would be 0; set the threshold itself, offline.epsilon_scale=0 offline.reward.epsilon=E")
        art.epsilon = c.epsilon_scale * step
        log.info("reward eps = %.3f (offline.epsilon_scale %.2f x the median step of %.3f between consecutive "
                 "prior frames in %s latents)", art.epsilon, c.epsilon_scale, step, run.cfg.represent.model)
    return art.epsilon


def _cvae_z(space, frames, batch: int = 1024) -> torch.Tensor:
    images = torch.from_numpy(frames.images)
    first = torch.from_numpy(frames.episode_starts)
    out = []
    for i in tqdm(range(0, len(images), batch), desc="CVAE latents of the prior frames", leave=False):
        x = images[i : i + batch].permute(0, 3, 1, 2).float().div_(255.0)
        x0 = images[first[i : i + batch]].permute(0, 3, 1, 2).float().div_(255.0)
        out.append(space.encode(x, x0).float().cpu())  # prior latents stay on the CPU, as the VQ-VAE's cache
    return torch.cat(out)


def sample_goal_latents(pixelcnn, codes_0: torch.Tensor, num_samples: int, seed: int) -> torch.Tensor:
    """(B*num_samples, D) goals from the PixelCNN for initial codes (B, G, G)."""
    return pixelcnn.sample_goals(codes_0=codes_0.long(), num_samples=num_samples, seed=seed)["z"]


def prior_goal_pool(run: Run, art: Artifacts, generator: torch.Generator) -> GoalPool | None:
    """Presampled affordance goals for every prior episode's first frame (cached in the phase dir);
    None when relabelling takes no affordance goals (offline.relabel.affordance=0) or there is no affordance model."""
    if run.cfg.offline.relabel.affordance == 0:
        return None  # sampling the PixelCNN for every prior episode would cost minutes for nothing
    ccrig = run.cfg.represent.model == "ccvae"
    pixelcnn = None if ccrig else affordance_model(run, art)
    if pixelcnn is None and not ccrig:
        return None
    path = run.phase_dir("offline") / "prior_goals.safetensors"
    frames = prior_frames(run, art)
    firsts = np.flatnonzero(frames.frame_index == 0)
    z = prior_z(run, art)
    if path.is_file():
        goals = load_file(path)["goals"]
    else:
        if ccrig:  # the CVAE's goals for each first image
            space = latent_space(run, art)
            initial = torch.from_numpy(frames.images[firsts]).permute(0, 3, 1, 2).float().div_(255.0)
            sample = space.sample_goals
        else:  # the PixelCNN's, from the cached codes of each first frame
            initial = prior_latents(run, art).codes[torch.from_numpy(firsts)]

            def sample(c, k, s):
                return sample_goal_latents(pixelcnn, c, k, s)
        goals = presample(
            sample,
            initial,
            PRIOR_GOALS_PER_EPISODE,
            seed=seeds.stream(run.cfg.seed, "offline.prior_goals"),
            desc="prior affordance goals",
        )
        tmp = path.with_name(path.stem + ".tmp.safetensors")
        save_file({"goals": goals.cpu().contiguous()}, str(tmp))
        tmp.replace(path)
    return GoalPool(z[firsts], goals.cpu(), generator).to(run.device)


def offline_optimizer_state(run: Run, policy) -> dict | None:
    """The offline phase's optimizer state, if its last checkpoint holds `policy`'s weights: the folder
    beside offline.path (a recipe run's `offline/model`) or this run's own offline/checkpoint."""
    c = run.cfg.offline
    folder = (Path(c.path).parent if c.path else run.phase_dir("offline")) / "checkpoint"
    found = find_checkpoint(folder) if folder.is_dir() else None
    if found is None:
        return None
    saved = load_file(str(found / "model" / "model.safetensors"))
    current = policy.state_dict()
    if saved.keys() != current.keys() or any(not torch.equal(saved[k], current[k].cpu()) for k in saved):
        log.info("online: %s holds other weights than the offline policy; the optimizer starts afresh", found)
        return None
    return load_training_state(found).optimizer


def make_awac(run: Run, latent_dim: int, **settings):
    """A new AWAC policy of the recipe's offline.policy.* settings (and `settings`, further AWACConfig fields)."""
    from val_lerobot.policies.awac.knobs import config
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy

    c = run.cfg.offline
    # The policy's image encoder (saved inside it): the VQ-VAE, or CCRIG's CVAE.
    encoder_dir = (run.done("represent") or {}).get("model")
    vqvae_dir = encoder_dir if run.cfg.represent.model == "vqvae" else None
    ccvae_dir = encoder_dir if run.cfg.represent.model == "ccvae" else None
    return AWACPolicy(config(c.policy, latent_dim=latent_dim, batch_size=c.batch_size,
                             vqvae_path=str(vqvae_dir) if vqvae_dir else None,
                             ccvae_path=str(ccvae_dir) if ccvae_dir else None, **settings)).to(run.device)


def phase_offline(run: Run, art: Artifacts) -> dict[str, Any]:
    c = run.cfg.offline
    out = run.phase_dir("offline")
    if c.path:
        art.policy = load_pretrained(c.path, "val_awac").to(run.device)
        return {"model": c.path, "trained": False}
    frames = prior_frames(run, art)
    z = prior_z(run, art)
    buffer = LatentReplayBuffer.from_arrays(
        z, frames.episode_index, frames.vectors[K.ACTION], capacity=len(z), device=run.device
    )
    generator = torch.Generator().manual_seed(seeds.stream(run.cfg.seed, "offline.batches"))
    pool = prior_goal_pool(run, art, generator)
    relabel = c.relabel
    if pool is None:  # no affordance model: its share of the goals goes to hindsight
        relabel = dataclasses.replace(relabel, future=relabel.future + relabel.affordance, affordance=0.0)
    epsilon = reward_epsilon(run, art)
    seeds.seed_at(run.cfg.seed, "offline", "init")  # the initial weights: whatever was loaded from disk before
    policy = make_awac(run, z.shape[1], goal_epsilon=float(epsilon))
    if not c.policy.critic:
        log.info("offline: behaviour cloning without critics (offline.policy.critic=false): every advantage weight is 1")
    sampler = TransitionSampler(buffer, c.batch_size, relabel, dataclasses.replace(c.reward, epsilon=epsilon), affordance=pool,
                                generator=generator)
    updater = AWACUpdater(policy)
    ckpt = out / "checkpoint"
    generators = training_generators(policy, generator)
    state = resume(ckpt, policy, generators)
    if state is not None:
        updater.load_state_dict(state.optimizer)
        log.info("offline AWAC: resuming at update %d", updater.num_updates)
    else:
        torch.manual_seed(seeds.stream(run.cfg.seed, "offline.init"))
    last: dict[str, float] = {}
    log_path = out / "metrics.jsonl"
    drop_rows_after(log_path, "step", updater.num_updates)  # rows a killed run logged past its last checkpoint
    bar = tqdm(desc="offline AWAC", total=c.steps, initial=updater.num_updates, leave=False)  # one bar, every chunk
    while updater.num_updates < c.steps:
        n = min(run.cfg.checkpoint_every, c.steps - updater.num_updates)
        last = run_updates(updater, sampler, n, log_every=n, bar=bar)
        bar.set_postfix({k: f"{v:.3g}" for k, v in last.items() if k in ("loss_pi", "loss_q")})
        record(log_path, {"step": updater.num_updates, **last}, phase="offline", step=updater.num_updates)
        checkpoint(ckpt, policy, updater.num_updates, updater.state_dict(), generators)
    bar.close()
    policy.eval()
    policy.save_pretrained(out / "model")
    art.policy = policy
    return {"model": str(out / "model"), "trained": True, "updates": updater.num_updates, "final": last,
            "transitions": int(buffer.num_transitions), "relabel": relabel.fractions(), "epsilon": epsilon}


def awac_policy(run: Run, art: Artifacts, phase: str = "offline"):
    """The latest AWAC policy: from this invocation, or loaded from `phase`'s model folder."""
    if art.policy is None:
        done = run.done(phase)
        if done is None:
            raise UserError(f"the {phase} phase has not run; give offline.path= to start from a trained policy")
        art.policy = load_pretrained(str(Path(done["model"])), "val_awac").to(run.device)
    return art.policy
