"""Which torch device a command trains and evaluates on: `device=auto|cpu|cuda[:N]`, resolved once.

`auto` is CUDA when torch sees a CUDA GPU, else the CPU. A CUDA request on a machine without CUDA,
or an index beyond the GPUs there, is a UserError naming what was asked and what exists. Models,
replay buffers and batches live on the resolved device; simulators stay on the CPU, and what is
saved (checkpoints, datasets, latent caches) is CPU tensors, so a run made on a GPU resumes and
evaluates on a CPU and back.
"""

from __future__ import annotations

import re

import torch

from val_lerobot.errors import ArgsError, UserError

DEVICE_CHOICES = "auto, cpu, cuda or cuda:N"
"""What `device=` accepts, as the messages name it."""

_PATTERN = re.compile(r"^(auto|cpu|cuda(:\d+)?)$")


def check_device_spec(key: str, spec: str) -> None:
    """ArgsError unless `spec` is auto, cpu, cuda or cuda:N (the syntax; availability: resolve_device)."""
    if not isinstance(spec, str) or not _PATTERN.match(spec.strip().lower()):
        raise ArgsError(f"{key} must be one of {DEVICE_CHOICES}, got {spec!r}")


def resolve_device(spec: str = "auto", key: str = "device") -> torch.device:
    """The torch.device of `spec` on this machine (module doc), or a UserError naming what exists."""
    check_device_spec(key, spec)
    spec = spec.strip().lower()
    have = torch.cuda.is_available()
    count = torch.cuda.device_count() if have else 0
    if spec == "auto":
        return torch.device("cuda" if have else "cpu")
    if spec == "cpu":
        return torch.device("cpu")
    exists = f"this machine has {count} CUDA device(s)" if have else "this machine has no CUDA device (torch " \
             f"{torch.__version__}{', built without CUDA' if torch.version.cuda is None else ''})"
    if not have:
        raise UserError(f"{key}={spec} asks for a CUDA GPU, but {exists}: give {key}=cpu or {key}=auto")
    index = int(spec.split(":")[1]) if ":" in spec else torch.cuda.current_device()
    if index >= count:
        raise UserError(f"{key}={spec} asks for CUDA device {index}, but {exists} (cuda:0"
                        f"{f' .. cuda:{count - 1}' if count > 1 else ''}): give one of those, or {key}=auto")
    return torch.device("cuda", index)


def module_device(module: torch.nn.Module) -> torch.device:
    """The device of a module's first parameter (or buffer); the CPU for one with neither."""
    for t in module.parameters():
        return t.device
    for t in module.buffers():
        return t.device
    return torch.device("cpu")


def to_device(tensors: dict, device: torch.device | str) -> dict:
    """A batch dict with every tensor on `device` (non-blocking from pinned memory; the same tensor
    where it is there already, so on the CPU nothing is copied)."""
    device = torch.device(device)
    return {k: v.to(device, non_blocking=True) if torch.is_tensor(v) else v for k, v in tensors.items()}
