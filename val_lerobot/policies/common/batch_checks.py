"""Validate the tensors a model is given and convert camera frames to the model's format.

Every check raises `UserError` naming the batch key and the expected shape, so a dataset with
the wrong camera, size or a NaN fails with one readable line instead of a shape error deep
inside a convolution.
"""

from __future__ import annotations

from collections.abc import Mapping

import torch
from torch import Tensor

from val_lerobot.errors import UserError


def check_finite(name: str, x: Tensor) -> None:
    """Raise UserError if `x` (batch key `name`) holds a NaN or an infinity."""
    if x.is_floating_point() and not bool(torch.isfinite(x).all()):
        bad = int((~torch.isfinite(x)).sum())
        raise UserError(
            f"batch key '{name}' holds {bad} non-finite value(s) (NaN/inf) in a tensor of shape "
            f"{tuple(x.shape)}; expected finite values"
        )


def image_batch(
    batch: Mapping[str, Tensor], key: str, size: int, *, leading_dims: int = 1
) -> Tensor:
    """`batch[key]` as float32 images in [0, 1], shape (*lead, 3, size, size).

    Accepts LeRobot's float CHW frames in [0, 1] and raw uint8 frames (CHW or HWC).
    `leading_dims` is the number of dimensions before the image (1: (B,), 2: (B, T)).
    """
    if key not in batch:
        raise UserError(
            f"batch has no camera key '{key}' (keys: {sorted(batch)}); expected images of shape "
            f"(B, 3, {size}, {size}) under that key: set the model's image_key to the dataset's camera"
        )
    x = batch[key]
    if not isinstance(x, Tensor):
        x = torch.as_tensor(x)
    expect = "(" + ", ".join(["B", "T"][:leading_dims]) + f", 3, {size}, {size})"
    if x.ndim != leading_dims + 3:
        raise UserError(f"batch key '{key}' has shape {tuple(x.shape)}; expected {expect}")
    if x.shape[-1] == 3 and x.shape[-3] != 3:  # HWC -> CHW
        x = x.movedim(-1, -3)
    if x.shape[-3:] != (3, size, size):
        raise UserError(
            f"batch key '{key}' has images of shape {tuple(x.shape[-3:])} (C, H, W); this model was "
            f"built for (3, {size}, {size}), expected batch shape {expect}"
        )
    if x.dtype == torch.uint8:
        return x.float().div_(255.0)
    x = x.float()
    check_finite(key, x)
    return x
