"""Loading a saved model of ours: a folder written by save_pretrained, or a Hub repo id."""

from __future__ import annotations

import importlib
import os
from pathlib import Path

from val_lerobot.errors import UserError
from val_lerobot.policies.common.checkpoint import read_config

MODEL_EXPECTED = ("expected a folder written by save_pretrained or a Hub repo id 'namespace/name' (a relative "
                  "folder path with one '/' reads as a repo id: write it ./a/b)")


def not_a_model(path: str) -> bool:
    """A path that is neither an existing folder nor shaped like a Hub repo id."""
    path = os.path.expanduser(path)
    return not Path(path).exists() and (path.startswith((".", "/")) or path.count("/") != 1)


def load_pretrained(path: str, expected_type: str):
    """A saved plugin model (folder or Hub repo id) of the expected type, or a clear error."""
    from lerobot.policies.factory import get_policy_class

    for sub in ("vqvae", "pixelcnn", "ccvae", "awac"):  # each sub-package registers its config type
        importlib.import_module(f"val_lerobot.policies.{sub}")
    path = os.path.expanduser(path)
    if not_a_model(path):
        raise UserError(f"model {path!r} not found: {MODEL_EXPECTED}")
    try:
        cfg = read_config(path)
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
