"""The phases of a recipe: each reads earlier artifacts, writes its own, and marks itself done.

collect -> represent -> afford -> offline -> online -> evaluate. A phase that finds its
DONE.json is skipped; a phase that finds a checkpoint resumes from it; a phase whose `path` is
set loads that artifact instead of training.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from val_lerobot import constants as K
from val_lerobot.datasets.frames import FrameTable, load_frames
from val_lerobot.errors import UserError
from val_lerobot.recipes.fit import fit
from val_lerobot.recipes.run import Run

log = logging.getLogger(__name__)


@dataclass
class Artifacts:
    """What the phases hand each other within one invocation (loaded lazily from the run dir)."""

    prior_root: Path | None = None
    frames: FrameTable | None = None
    representation: Any = None
    """The trained VQ-VAE (or CVAE) policy."""
    codes: np.ndarray | None = None
    """(N, G, G) int16 code indices of every prior frame (VQ-VAE only)."""
    affordance: Any = None
    extra: dict[str, Any] = field(default_factory=dict)


# --------------------------------------------------------------------------- collect


def phase_collect(run: Run, art: Artifacts) -> dict[str, Any]:
    """Find, pull or collect the prior dataset."""
    d = run.cfg.data
    root = Path(d.root) if d.root is not None else run.dir / "prior"
    if (root / "meta" / "info.json").is_file() and (root / "meta" / "episodes").is_dir():
        log.info("prior data: using the dataset at %s", root)
    elif d.repo_id is not None:
        from val_lerobot.datasets.hub import PullConfig, pull_dataset

        log.info("prior data: pulling %s into %s", d.repo_id, root)
        pull_dataset(PullConfig(repo_id=d.repo_id, root=root))
    elif d.root is not None:
        raise UserError(f"data.root={root} holds no LeRobot dataset (meta/info.json missing)")
    else:
        from val_lerobot.datasets.collect import CollectConfig, collect

        log.info("prior data: collecting %d play episodes into %s", d.num_episodes, root)
        collect(
            CollectConfig(
                num_episodes=d.num_episodes,
                split="train",
                seed=run.cfg.seed,
                max_steps=d.max_steps,
                policy=d.policy,
                repo_id=f"local/{run.cfg.name}_prior",
                root=root,
                workers=d.workers,
                image_size=d.image_size,
            )
        )
    art.prior_root = root
    return {"root": str(root)}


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


# --------------------------------------------------------------------------- represent


def _image_batches(images: np.ndarray, batch_size: int):
    """sample_batch for fit(): random frames as float (B, 3, H, W) in [0, 1]."""
    data = torch.from_numpy(images)  # (N, H, W, 3) uint8, shared memory

    def sample(gen: torch.Generator) -> dict:
        idx = torch.randint(len(data), (batch_size,), generator=gen)
        return {K.OBS_IMAGE: data[idx].permute(0, 3, 1, 2).float().div_(255.0)}

    return sample


def _pair_batches(images: np.ndarray, starts: np.ndarray, batch_size: int):
    """sample_batch for fit(): (x_0, x_t) pairs of the same episode as (B, 2, 3, H, W)."""
    data = torch.from_numpy(images)
    first = torch.from_numpy(starts)

    def sample(gen: torch.Generator) -> dict:
        t = torch.randint(len(data), (batch_size,), generator=gen)
        pair = torch.stack([data[first[t]], data[t]], dim=1)  # (B, 2, H, W, 3)
        return {K.OBS_IMAGE: pair.permute(0, 1, 4, 2, 3).float().div_(255.0)}

    return sample


def load_pretrained(path: str, expected_type: str):
    """A saved plugin model (folder or Hub repo id) of the expected type, or a clear error."""
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.policies.factory import get_policy_class

    import val_lerobot.policies  # noqa: F401  (registers our types)

    try:
        cfg = PreTrainedConfig.from_pretrained(path)
    except Exception as e:
        raise UserError(f"cannot load a model config from {path!r} ({type(e).__name__}: {e})") from e
    if cfg.type != expected_type:
        raise UserError(f"{path!r} holds a '{cfg.type}' checkpoint; this phase expects '{expected_type}'")
    cfg.device = "cpu"
    return get_policy_class(cfg.type).from_pretrained(path, config=cfg)


def phase_represent(run: Run, art: Artifacts) -> dict[str, Any]:
    """Train the VQ-VAE (or the CVAE of the CCRIG baseline) on every prior frame."""
    c = run.cfg.represent
    out = run.phase_dir("represent")
    model_type = {"vqvae": "val_vqvae", "ccvae": "val_ccvae"}[c.model]
    if c.path:
        art.representation = load_pretrained(c.path, model_type)
        return {"model": c.path, "trained": False}
    frames = prior_frames(run, art)
    size = run.cfg.data.image_size
    if c.model == "vqvae":
        from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
        from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

        policy = VQVAEPolicy(VQVAEConfig(device="cpu", image_size=size, bf16=c.bf16))
        sample = _image_batches(frames.images, c.batch_size)
    else:
        from val_lerobot.policies.ccvae.configuration_ccvae import CCVAEConfig
        from val_lerobot.policies.ccvae.modeling_ccvae import CCVAEPolicy

        policy = CCVAEPolicy(CCVAEConfig(device="cpu", image_size=size, bf16=c.bf16))
        sample = _pair_batches(frames.images, frames.episode_starts, c.batch_size)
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
    policy.save_pretrained(out / "model")
    art.representation = policy
    return {"model": str(out / "model"), "trained": True, "final": last, "frames": len(frames)}


def representation(run: Run, art: Artifacts):
    if art.representation is None:
        done = run.done("represent")
        if done is None:
            raise UserError("the represent phase has not run; do not skip it without represent.path=")
        model_type = {"vqvae": "val_vqvae", "ccvae": "val_ccvae"}[run.cfg.represent.model]
        art.representation = load_pretrained(done["model"], model_type)
    return art.representation


# --------------------------------------------------------------------------- afford


@torch.no_grad()
def encode_codes(vqvae, images: np.ndarray, batch_size: int = 1024) -> np.ndarray:
    """Code indices (N, G, G) int16 of uint8 frames (N, H, W, 3), in batches."""
    vqvae.eval()
    out = []
    for i in range(0, len(images), batch_size):
        x = torch.from_numpy(images[i : i + batch_size]).permute(0, 3, 1, 2).float().div_(255.0)
        out.append(vqvae.encode_indices(x).to(torch.int16).numpy())
    return np.concatenate(out) if out else np.zeros((0, 0, 0), dtype=np.int16)


def prior_codes(run: Run, art: Artifacts) -> np.ndarray:
    if art.codes is None:
        path = run.phase_dir("represent") / "codes.npy"
        if path.is_file():
            art.codes = np.load(path)
        else:
            art.codes = encode_codes(representation(run, art), prior_frames(run, art).images)
            tmp = path.with_name("codes.tmp.npy")
            np.save(tmp, art.codes)
            tmp.replace(path)
    return art.codes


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
        PixelCNNConfig(device="cpu", vqvae_path=str(vqvae_dir), bf16=c.bf16, temperature=c.temperature)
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
