"""Configuration of the VQ-VAE representation model (`--policy.type=val_vqvae`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs.policies import PreTrainedConfig
from lerobot.configs.types import NormalizationMode

from val_lerobot.constants import IMAGE_SIZE, OBS_IMAGE
from val_lerobot.policies.common.config import ImageModelConfigMixin, identity_normalization


@PreTrainedConfig.register_subclass("val_vqvae")
@dataclass
class VQVAEConfig(ImageModelConfigMixin, PreTrainedConfig):
    """The paper's VQ-VAE: 48x48 RGB -> 12x12 grid of 5-d codes from a 512-entry codebook.

    Defaults follow PAPER_NOTES.md (rlkit `vq_vae.py`); the latent `z` used by the policy and the
    reward is the quantized grid flattened channel-first: (5, 12, 12) -> 720 floats.
    """

    image_key: str = OBS_IMAGE
    """Batch key of the camera frames to encode."""
    image_size: int = IMAGE_SIZE
    """Square input size in pixels; the grid is image_size / 4 on a side."""
    num_embeddings: int = 512
    """Codebook size K."""
    embedding_dim: int = 5
    """Dimension D of each code; z has D * (image_size/4)^2 floats."""
    first_channels: int = 64
    """Channels of the first stride-2 conv (and of the last transposed conv's input)."""
    hidden_channels: int = 128
    """Channels of the second stride-2 conv, the 3x3 conv and the residual stack."""
    residual_channels: int = 64
    """Bottleneck channels inside each residual block (3x3 conv to this, 1x1 back)."""
    num_residual_layers: int = 3
    """Residual blocks in the encoder and in the decoder."""
    commitment_cost: float = 0.25
    """Weight beta of the commitment term ||z_e - sg(z_q)||^2."""
    augment: bool = True
    """Apply the paper's colour jitter and random resized crop to training batches."""
    brightness: tuple[float, float] = (0.75, 1.25)
    """Colour jitter: brightness factor range."""
    contrast: tuple[float, float] = (0.9, 1.1)
    """Colour jitter: contrast factor range."""
    saturation: tuple[float, float] = (0.9, 1.1)
    """Colour jitter: saturation factor range."""
    hue: tuple[float, float] = (-0.1, 0.1)
    """Colour jitter: hue shift range, in turns of the colour wheel."""
    crop_scale: tuple[float, float] = (0.9, 1.0)
    """Random resized crop: area fraction range."""
    crop_ratio: tuple[float, float] = (0.9, 1.1)
    """Random resized crop: aspect ratio range."""
    usage_decay: float = 0.99
    """Decay of the running per-code usage used to count dead codes."""
    dead_code_threshold: float = 1e-4
    """A code whose running usage fraction is below this (vs 1/K uniform) counts as dead."""
    bf16: bool = False
    """Run forward/backward under bfloat16 autocast where bf16 is native (2-3x faster there; fp32 on a CPU
    without it, where emulated bf16 is 8-17x slower: policies/common/precision.py)."""
    optimizer_lr: float = 1e-3
    """Adam learning rate (paper: 1e-3)."""
    optimizer_grad_clip_norm: float = 0.0
    """Gradient clipping norm; 0 disables (the paper does not clip)."""

    normalization_mapping: dict[str, NormalizationMode] = field(default_factory=identity_normalization)
    """No normalization: images are used in [0, 1]; other features are ignored."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.image_size % 4 != 0:
            raise ValueError(f"image_size must be a multiple of 4 (two stride-2 convs), got {self.image_size}")
        if self.num_embeddings < 2 or self.embedding_dim < 1:
            raise ValueError("num_embeddings must be >= 2 and embedding_dim >= 1")
        if self.commitment_cost < 0:
            raise ValueError(f"commitment_cost must be >= 0, got {self.commitment_cost}")

    @property
    def grid_size(self) -> int:
        """Side of the code grid (12 for 48x48 images)."""
        return self.image_size // 4

    @property
    def latent_dim(self) -> int:
        """Floats in the continuous latent z (720 by default)."""
        return self.embedding_dim * self.grid_size**2

    @property
    def observation_delta_indices(self) -> None:
        return None
