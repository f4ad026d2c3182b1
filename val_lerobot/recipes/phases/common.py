"""What the phases share: the Artifacts handed between them and loaders of earlier artifacts."""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from val_lerobot.datasets.frames import FrameTable, load_frames
from val_lerobot.errors import UserError
from val_lerobot.policies import MODEL_EXPECTED, load_pretrained, not_a_model
from val_lerobot.policies.common.config import reconfigure
from val_lerobot.recipes.run import Run

log = logging.getLogger(__name__)


@dataclass
class Artifacts:
    """What the phases hand each other within one invocation (loaded lazily from the run dir)."""

    prior_root: Path | None = None
    frames: FrameTable | None = None
    representation: Any = None
    """The trained VQ-VAE (or CVAE) policy."""
    latents: Any = None
    """The LatentCache of the prior frames (VQ-VAE code indices; z = codebook[codes])."""
    affordance: Any = None
    """The trained PixelCNN (None without one)."""
    space: Any = None
    """The policy's latent space and goal sampler (rl/latent_space.py)."""
    z: Any = None
    """(N, D) latents of every prior frame."""
    epsilon: float | None = None
    """The reward's eps measured on the prior latents (offline.epsilon_scale > 0)."""
    policy: Any = None
    """The latest AWAC policy (offline, then online)."""


def prior_frames(run: Run, art: Artifacts) -> FrameTable:
    if art.frames is None:
        if art.prior_root is None:
            art.prior_root = Path(run.done("collect")["root"])  # type: ignore[index]
        art.frames = load_frames(art.prior_root)
        if art.frames.images.shape[1] != run.cfg.data.image_size:
            raise UserError(
                f"the prior dataset {art.prior_root} has {art.frames.images.shape[1]}px frames; "
                f"the recipe expects data.image_size={run.cfg.data.image_size}"
            )
    return art.frames


def check_given_models(run: Run) -> None:
    """Refuse a given model path (`represent.path=`, `afford.path=`, `offline.path=`) that does not exist,
    before the run dir is written: its config.yaml would pin the wrong path, and the rerun with the
    right one would be refused as a different run. Phases already done are not checked, nor afford.path
    where afford.model takes no PixelCNN. (evaluate.goal_images: evaluate.check_evaluation_tasks.)"""
    types = {"represent": {"vqvae": "val_vqvae", "ccvae": "val_ccvae"}[run.cfg.represent.model],
             "afford": "val_pixelcnn", "offline": "val_awac"}
    for phase in ("represent", "afford", "offline"):
        path = getattr(run.cfg, phase).path
        ignored = phase == "afford" and run.cfg.afford.model != "pixelcnn"
        if path and not ignored and run.done(phase) is None and not_a_model(path):
            raise UserError(f"{phase}.path={path}: model not found: {MODEL_EXPECTED}")
        if path and not ignored and run.done(phase) is None and Path(os.path.expanduser(path)).is_dir():
            try:  # a local folder: load it now (weights readable, config matching them), not phases later
                load_pretrained(path, types[phase])
            except UserError as e:
                raise UserError(f"{phase}.path={path}: {e}") from None


def check_given_data(run: Run) -> None:
    """Refuse a damaged or hostile prior dataset (data.root=) before the run dir is written or a phase
    trains on it: `validate_dataset`'s one line (schema, paths, readable files, episodes vs data)."""
    d = run.cfg.data
    if run.done("collect") is not None or "collect" in run.cfg.skip or d.root is None:
        return
    root = Path(d.root).expanduser()
    if (root / "meta" / "info.json").is_file():
        from val_lerobot.datasets.scene_version import check_scene_version
        from val_lerobot.datasets.validate import validate_dataset

        if run.cfg.env == "sim":
            check_scene_version(root)  # a prior of another scene version: the plainer message first

        try:
            validate_dataset(root)
        except UserError as e:
            raise UserError(f"data.root={d.root}: {e}") from None
    elif d.repo_id is None:
        raise UserError(f"data.root={d.root} holds no LeRobot dataset (meta/info.json missing); expected a "
                        "LeRobotDataset v3.0 folder, or give data.repo_id= to pull one into it")


def representation(run: Run, art: Artifacts):
    if art.representation is None:
        done = run.done("represent")
        if done is None:
            raise UserError("the represent phase has not run; do not skip it without represent.path=")
        model_type = {"vqvae": "val_vqvae", "ccvae": "val_ccvae"}[run.cfg.represent.model]
        art.representation = load_pretrained(done["model"], model_type).to(run.device)
    return art.representation


def latent_space(run: Run, art: Artifacts):
    """The policy's latent space and goal sampler: VQ-VAE + PixelCNN (VAL) or the CVAE (CCRIG)."""
    if art.space is None:
        from val_lerobot.rl.latent_space import CVAELatents, VQLatents

        rep = representation(run, art)
        if run.cfg.represent.model == "ccvae":
            art.space = CVAELatents(rep)
        else:
            art.space = VQLatents(rep, affordance_model(run, art))
    return art.space


def affordance_model(run: Run, art: Artifacts):
    """The PixelCNN of the afford phase (None without one), sampling at the recipe's afford.temperature."""
    if art.affordance is None:
        done = run.done("afford")
        if done is None or done.get("model") is None:
            return None
        art.affordance = load_pretrained(done["model"], "val_pixelcnn").to(run.device)
    pixelcnn, t = art.affordance, run.cfg.afford.temperature
    if pixelcnn.config.temperature != t:  # a model from afford.path or a Hub repo, saved with another default
        log.info("afford: goals sampled at afford.temperature=%g (the checkpoint's default: %g)",
                 t, pixelcnn.config.temperature)
        art.affordance = reconfigure(pixelcnn, temperature=t)
    return art.affordance


def prior_latents(run: Run, art: Artifacts):
    """The latent cache of the prior dataset for this run's VQ-VAE (built beside the dataset once,
    keyed by the encoder's hash, and shared by every run that uses the same data and encoder)."""
    if art.latents is None:
        from val_lerobot.datasets.latent_cache import build_latent_cache

        frames = prior_frames(run, art)
        rep = representation(run, art)
        in_memory = frames if frames.image_key == rep.config.image_key else None
        art.latents = build_latent_cache(art.prior_root, rep, frames=in_memory)
        if len(art.latents) != len(frames):
            raise UserError(f"latent cache {art.latents.path} has {len(art.latents)} rows for {len(frames)} frames")
    return art.latents
