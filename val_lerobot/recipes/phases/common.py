"""What the phases share: the Artifacts handed between them and loaders of earlier artifacts."""

from __future__ import annotations

import importlib
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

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
    codes: np.ndarray | None = None
    """(N, G, G) int16 code indices of every prior frame (VQ-VAE only)."""
    affordance: Any = None
    extra: dict[str, Any] = field(default_factory=dict)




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


def load_pretrained(path: str, expected_type: str):
    """A saved plugin model (folder or Hub repo id) of the expected type, or a clear error."""
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.policies.factory import get_policy_class

    for sub in ("vqvae", "pixelcnn", "ccvae", "awac"):  # each sub-package registers its config type
        importlib.import_module(f"val_lerobot.policies.{sub}")
    try:
        cfg = PreTrainedConfig.from_pretrained(path)
    except Exception as e:
        raise UserError(f"cannot load a model config from {path!r} ({type(e).__name__}: {e})") from e
    if cfg.type != expected_type:
        raise UserError(f"{path!r} holds a '{cfg.type}' checkpoint; this phase expects '{expected_type}'")
    cfg.device = "cpu"
    return get_policy_class(cfg.type).from_pretrained(path, config=cfg)


def representation(run: Run, art: Artifacts):
    if art.representation is None:
        done = run.done("represent")
        if done is None:
            raise UserError("the represent phase has not run; do not skip it without represent.path=")
        model_type = {"vqvae": "val_vqvae", "ccvae": "val_ccvae"}[run.cfg.represent.model]
        art.representation = load_pretrained(done["model"], model_type)
    return art.representation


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
