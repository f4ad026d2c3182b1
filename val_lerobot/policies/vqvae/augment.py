"""The paper's image augmentations as batched tensor ops: colour jitter and random resized crop.

Each sample draws its own factors; everything runs as a few vectorised ops on the whole batch
(no per-image Python loop), so augmentation costs far less than the VQ-VAE step it feeds.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor

_GRAY = (0.299, 0.587, 0.114)  # ITU-R 601 luma, as torchvision's rgb_to_grayscale


def _uniform(n: int, lo_hi: tuple[float, float], like: Tensor, generator: torch.Generator | None) -> Tensor:
    lo, hi = lo_hi
    u = torch.rand(n, generator=generator, device=like.device, dtype=like.dtype)
    return lo + (hi - lo) * u


def _gray(x: Tensor) -> Tensor:
    """(B, 3, H, W) -> (B, 1, H, W) luma."""
    w = x.new_tensor(_GRAY).view(1, 3, 1, 1)
    return (x * w).sum(1, keepdim=True)


def _hue_matrices(shift: Tensor) -> Tensor:
    """(B,) hue shifts in turns -> (B, 3, 3) RGB matrices rotating chroma about the gray axis.

    Note: a rotation in YIQ space, not torchvision's HSV round trip; same range and intent,
    linear and cheap. (docs/paper_deviations.md)
    """
    to_yiq = shift.new_tensor([[0.299, 0.587, 0.114], [0.596, -0.274, -0.322], [0.211, -0.523, 0.312]])
    to_rgb = torch.linalg.inv(to_yiq)
    theta = shift * 2 * math.pi
    cos, sin = torch.cos(theta), torch.sin(theta)
    rot = torch.zeros(shift.shape[0], 3, 3, dtype=shift.dtype, device=shift.device)
    rot[:, 0, 0] = 1
    rot[:, 1, 1], rot[:, 1, 2] = cos, -sin
    rot[:, 2, 1], rot[:, 2, 2] = sin, cos
    return to_rgb @ rot @ to_yiq


def color_jitter(
    x: Tensor,
    brightness: tuple[float, float],
    contrast: tuple[float, float],
    saturation: tuple[float, float],
    hue: tuple[float, float],
    generator: torch.Generator | None = None,
) -> Tensor:
    """Per-sample brightness, contrast, saturation and hue jitter of (B, 3, H, W) images in [0, 1]."""
    B = x.shape[0]
    b = _uniform(B, brightness, x, generator).view(B, 1, 1, 1)
    c = _uniform(B, contrast, x, generator).view(B, 1, 1, 1)
    s = _uniform(B, saturation, x, generator).view(B, 1, 1, 1)
    h = _uniform(B, hue, x, generator)
    x = (x * b).clamp(0, 1)
    mean = _gray(x).mean(dim=(2, 3), keepdim=True)
    x = (mean + c * (x - mean)).clamp(0, 1)
    g = _gray(x)
    x = (g + s * (x - g)).clamp(0, 1)
    x = torch.einsum("bij,bjhw->bihw", _hue_matrices(h), x)
    return x.clamp(0, 1)


def random_resized_crop(
    x: Tensor,
    scale: tuple[float, float],
    ratio: tuple[float, float],
    generator: torch.Generator | None = None,
) -> Tensor:
    """Per-sample crop of area fraction `scale` and aspect `ratio`, resized back to (H, W).

    Note: bilinear resampling with one `grid_sample` call, no antialias filter (docs/paper_deviations.md). The crops are >= 90% of the image, so
    resizing them back up needs no antialiasing filter.
    """
    B, _, H, W = x.shape
    area = _uniform(B, scale, x, generator)
    log_r = _uniform(B, (math.log(ratio[0]), math.log(ratio[1])), x, generator)
    r = torch.exp(log_r)
    w = torch.sqrt(area * r).clamp(max=1.0)  # crop width as a fraction of W
    h = torch.sqrt(area / r).clamp(max=1.0)
    cx = (1 - w) * (2 * torch.rand(B, generator=generator, dtype=x.dtype, device=x.device) - 1)
    cy = (1 - h) * (2 * torch.rand(B, generator=generator, dtype=x.dtype, device=x.device) - 1)
    theta = torch.zeros(B, 2, 3, dtype=x.dtype, device=x.device)
    theta[:, 0, 0], theta[:, 0, 2] = w, cx  # normalised coords: [-1, 1] -> crop window
    theta[:, 1, 1], theta[:, 1, 2] = h, cy
    grid = F.affine_grid(theta, (B, 3, H, W), align_corners=False)
    return F.grid_sample(x, grid, mode="bilinear", padding_mode="border", align_corners=False)
