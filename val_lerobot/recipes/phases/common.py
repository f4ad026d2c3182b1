"""What the phases share: the Artifacts handed between them and loaders of earlier artifacts."""

from __future__ import annotations

import importlib
import logging
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from val_lerobot.datasets.frames import FrameTable, load_frames
from val_lerobot.errors import UserError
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
    extra: dict[str, Any] = field(default_factory=dict)




def seed_at(seed: int, phase: str, purpose: str) -> None:
    """Seed the global RNGs for one use (e.g. a model's initial weights) from (seed, phase, purpose) alone.

    Called right before the use, so what it draws cannot depend on what ran before it in the process:
    loading an earlier phase's model from disk (a resumed run) or finding it in memory (an uninterrupted
    one) consumes random numbers differently.
    """
    import random
    import zlib

    import numpy as np
    import torch

    s = int(np.random.SeedSequence([seed, zlib.crc32(phase.encode()), zlib.crc32(purpose.encode())]).generate_state(1)[0])
    random.seed(s)
    np.random.seed(s)
    torch.manual_seed(s)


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


MODEL_EXPECTED = ("expected a folder written by save_pretrained or a Hub repo id 'namespace/name' (a relative "
                  "folder path with one '/' reads as a repo id: write it ./a/b)")


def not_a_model(path: str) -> bool:
    """A path that is neither an existing folder nor shaped like a Hub repo id."""
    path = os.path.expanduser(path)
    return not Path(path).exists() and (path.startswith((".", "/")) or path.count("/") != 1)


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
        from val_lerobot.datasets.validate import validate_dataset

        try:
            validate_dataset(root)
        except UserError as e:
            raise UserError(f"data.root={d.root}: {e}") from None
    elif d.repo_id is None:
        raise UserError(f"data.root={d.root} holds no LeRobot dataset (meta/info.json missing); expected a "
                        "LeRobotDataset v3.0 folder, or give data.repo_id= to pull one into it")


def load_pretrained(path: str, expected_type: str):
    """A saved plugin model (folder or Hub repo id) of the expected type, or a clear error."""
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.policies.factory import get_policy_class

    for sub in ("vqvae", "pixelcnn", "ccvae", "awac"):  # each sub-package registers its config type
        importlib.import_module(f"val_lerobot.policies.{sub}")
    path = os.path.expanduser(path)
    if not_a_model(path):
        raise UserError(f"model {path!r} not found: {MODEL_EXPECTED}")
    try:
        cfg = PreTrainedConfig.from_pretrained(path)
    except Exception as e:
        raise UserError(f"cannot load a model config from {path!r} ({type(e).__name__}: {e})") from e
    if cfg.type != expected_type:
        raise UserError(f"{path!r} holds a '{cfg.type}' checkpoint; this phase expects '{expected_type}'")
    cfg.device = "cpu"
    import torch

    # Building the module draws initial weights from the global RNG before the saved ones replace them:
    # a load must leave the RNG as it found it, or a resumed run would draw other numbers than an uninterrupted one.
    try:
        with torch.random.fork_rng(devices=[]):
            return get_policy_class(cfg.type).from_pretrained(path, config=cfg)
    except UserError:
        raise
    except Exception as e:  # a truncated weights file, a config.json that does not match its tensors, ...
        raise UserError(_load_error(path, e)) from e


def _load_error(path: str, e: BaseException) -> str:
    """One line saying which file of a saved model is wrong, from the exception loading it raised."""
    weights, config = Path(path) / "model.safetensors", Path(path) / "config.json"
    text = " ".join(str(e).split())
    text = text if len(text) <= 240 else text[:240] + "..."
    kind = type(e).__name__
    if "Safetensor" in kind or "header" in text.lower() or "deserializ" in text.lower():
        return f"{weights} is not a readable safetensors file ({kind}: {text}); save the model again"
    if "size mismatch" in text or "Missing key" in text or "Unexpected key" in text or "shape" in text:
        return f"{config} does not match the tensors in {weights} ({kind}: {text})"
    return f"the model in {path} does not load with its {config.name} ({kind}: {text})"


def representation(run: Run, art: Artifacts):
    if art.representation is None:
        done = run.done("represent")
        if done is None:
            raise UserError("the represent phase has not run; do not skip it without represent.path=")
        model_type = {"vqvae": "val_vqvae", "ccvae": "val_ccvae"}[run.cfg.represent.model]
        art.representation = load_pretrained(done["model"], model_type)
    return art.representation


def latent_space(run: Run, art: Artifacts):
    """The policy's latent space and goal sampler: VQ-VAE + PixelCNN (VAL) or the CVAE (CCRIG)."""
    if "space" not in art.extra:
        from val_lerobot.rl.latent_space import CVAELatents, VQLatents

        rep = representation(run, art)
        if run.cfg.represent.model == "ccvae":
            art.extra["space"] = CVAELatents(rep)
        else:
            art.extra["space"] = VQLatents(rep, affordance_model(run, art))
    return art.extra["space"]


def affordance_model(run: Run, art: Artifacts):
    """The PixelCNN of the afford phase (None without one), sampling at the recipe's afford.temperature."""
    if art.affordance is None:
        done = run.done("afford")
        if done is None or done.get("model") is None:
            return None
        art.affordance = load_pretrained(done["model"], "val_pixelcnn")
    pixelcnn, t = art.affordance, run.cfg.afford.temperature
    if pixelcnn.config.temperature != t:  # a model from afford.path or a Hub repo, saved with another default
        log.info("afford: goals sampled at afford.temperature=%g (the checkpoint's default: %g)",
                 t, pixelcnn.config.temperature)
        pixelcnn.config.temperature = t
    return pixelcnn


def prior_latents(run: Run, art: Artifacts):
    """The latent cache of the prior dataset for this run's VQ-VAE (built beside the dataset once,
    keyed by the encoder's hash, and shared by every run that uses the same data and encoder)."""
    if art.latents is None:
        from val_lerobot.datasets.latent_cache import build_latent_cache

        frames = prior_frames(run, art)
        art.latents = build_latent_cache(art.prior_root, representation(run, art))
        if len(art.latents) != len(frames):
            raise UserError(f"latent cache {art.latents.path} has {len(art.latents)} rows for {len(frames)} frames")
    return art.latents
