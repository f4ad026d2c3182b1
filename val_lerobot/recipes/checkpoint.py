"""Resumable training state: model weights (safetensors), optimizer, RNG state and step, atomically.

Layout of a checkpoint folder `<phase>/checkpoint/`:
  model/            the policy's save_pretrained folder (config.json + model.safetensors)
  state.pt          optimizer state, generator states, step (CPU tensors and plain data only,
                    loaded with weights_only=True onto the CPU; the optimizer moves its state to its
                    parameters' device, so a checkpoint goes on on any device)
A checkpoint is written to `checkpoint.tmp/` and renamed over the old one, so a kill at any moment
leaves either the previous complete checkpoint or the new one.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch
from safetensors.torch import load_model

from val_lerobot.errors import UserError


@dataclass
class TrainingState:
    """What a training loop needs to continue exactly where it stopped."""

    step: int
    optimizer: dict
    generators: dict[str, torch.Tensor]
    """Named torch.Generator states (batch sampling, augmentation noise, ...)."""
    extra: dict[str, Any]


def save_checkpoint(folder: Path, policy, state: TrainingState) -> Path:
    """Write policy + state to `folder` atomically (tmp folder, then rename)."""
    folder = Path(folder)
    tmp = folder.with_name(folder.name + ".tmp")
    try:
        if tmp.exists():
            shutil.rmtree(tmp)
        tmp.mkdir(parents=True)
        policy.save_pretrained(tmp / "model")
        torch.save(
            _on_cpu({"step": state.step, "optimizer": state.optimizer, "generators": state.generators,
                     "extra": state.extra}),
            tmp / "state.pt",
        )
    except OSError as e:  # e.g. a full disk: no half-written checkpoint.tmp left, the previous checkpoint stands
        from val_lerobot.errors import os_error

        shutil.rmtree(tmp, ignore_errors=True)
        raise os_error(e, tmp, _checkpoint_bytes(policy, state)) from e
    old = folder.with_name(folder.name + ".old")
    if folder.exists():
        if old.exists():
            shutil.rmtree(old)
        os.replace(folder, old)
    os.replace(tmp, folder)
    shutil.rmtree(old, ignore_errors=True)
    return folder


def _on_cpu(obj):
    """`obj` with every tensor in it on the CPU, so that a checkpoint written on a GPU loads on a machine
    without one (the weights: safetensors, CPU too). What is on the CPU already comes back as the very same
    object, containers included, so a CPU run's state.pt is the same bytes as before."""
    if torch.is_tensor(obj):
        return obj.cpu()
    if isinstance(obj, dict):
        new = {k: _on_cpu(v) for k, v in obj.items()}
        return obj if all(new[k] is v for k, v in obj.items()) else new
    if isinstance(obj, (list, tuple)):
        new = [_on_cpu(v) for v in obj]
        return obj if all(a is b for a, b in zip(new, obj)) else type(obj)(new)
    return obj


def _checkpoint_bytes(policy, state: TrainingState) -> int:
    """About the size of a checkpoint: the weights plus the optimizer's tensors."""
    def size(obj) -> int:
        if torch.is_tensor(obj):
            return obj.numel() * obj.element_size()
        if isinstance(obj, dict):
            return sum(size(v) for v in obj.values())
        if isinstance(obj, (list, tuple)):
            return sum(size(v) for v in obj)
        return 0

    return size(policy.state_dict()) + size(state.optimizer) + size(state.generators)


def find_checkpoint(folder: Path) -> Path | None:
    """The complete checkpoint at `folder`, or the previous one if a kill hit between the renames."""
    folder = Path(folder)
    for cand in (folder, folder.with_name(folder.name + ".old")):
        if (cand / "state.pt").is_file() and (cand / "model" / "model.safetensors").is_file():
            return cand
    return None


def load_training_state(folder: Path) -> TrainingState:
    """Read `state.pt` of a checkpoint (tensors and plain data only: no pickled code)."""
    path = Path(folder) / "state.pt"
    try:
        raw = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:  # a truncated or foreign file
        raise UserError(f"checkpoint state {path} cannot be read ({type(e).__name__}: {e}); delete it to restart") from e
    return TrainingState(step=int(raw["step"]), optimizer=raw["optimizer"], generators=raw["generators"], extra=raw["extra"])


def training_generators(policy, batches: torch.Generator) -> dict[str, torch.Generator]:
    """Every generator whose state decides what training does next: the batch sampler's and the
    policy's own (e.g. the VQ-VAE's augmentation noise). The global torch RNG is saved beside them."""
    own = {f"policy.{k}": g for k, g in vars(policy).items() if isinstance(g, torch.Generator)}
    return {"batches": batches, **own}


def checkpoint(folder: Path, policy, step: int, optimizer_state: dict, generators: dict[str, torch.Generator],
               extra: dict[str, Any] | None = None) -> Path:
    """Save policy, optimizer, step and the state of `generators` and of the global torch RNG."""
    states = {name: g.get_state() for name, g in generators.items()}
    states["torch_global"] = torch.get_rng_state()
    return save_checkpoint(folder, policy, TrainingState(step, optimizer_state, states, extra or {}))


def resume(folder: Path, policy, generators: dict[str, torch.Generator]) -> TrainingState | None:
    """Load the checkpoint at `folder` (if any) into `policy`, `generators` and the global torch RNG.

    Returns its TrainingState (the caller restores its optimizer from `.optimizer`), or None.
    """
    found = find_checkpoint(folder)
    if found is None:
        return None
    state = load_training_state(found)
    load_model(policy, str(found / "model" / "model.safetensors"))
    for name, g in generators.items():
        if name not in state.generators:
            raise UserError(f"checkpoint {found} has no state for generator '{name}'; it was written by another version")
        g.set_state(state.generators[name])
    torch.set_rng_state(state.generators["torch_global"])
    return state
