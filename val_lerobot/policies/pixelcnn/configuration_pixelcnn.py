"""Configuration of the conditional PixelCNN affordance model (`--policy.type=val_pixelcnn`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs.policies import PreTrainedConfig
from lerobot.configs.types import NormalizationMode

from val_lerobot.constants import OBS_IMAGE
from val_lerobot.policies.common.config import ImageModelConfigMixin, identity_normalization

CONDITIONING_MODES = ("global", "spatial")


@PreTrainedConfig.register_subclass("val_pixelcnn")
@dataclass
class PixelCNNConfig(ImageModelConfigMixin, PreTrainedConfig):
    """Gated PixelCNN p(codes_t | z_0) over the VQ-VAE's 12x12 code grid (PAPER_NOTES.md).

    Training pairs under `lerobot-train`: the config asks the dataset for the image at two
    offsets, `-first_frame_offset` and 0 frames. LeRobot clamps an offset that falls before the
    episode start to the episode's first frame, so each sample is (x_0 of its episode, x_t).
    """

    vqvae_path: str | None = None
    """Directory of a trained `val_vqvae` checkpoint (save_pretrained output). Required for
    training on images; without it a freshly initialised VQ-VAE is used (tests only)."""
    image_key: str = OBS_IMAGE
    """Batch key of the camera frames (x_0 and x_t are taken from it)."""
    channels: int = 144
    """Channels of both stacks; the codes are embedded to this size."""
    num_layers: int = 15
    """Gated layers: one mask-A layer then mask-B residual layers."""
    first_kernel: int = 7
    """Kernel size of the first (mask-A) layer."""
    kernel: int = 3
    """Kernel size of the mask-B layers."""
    head_channels: int = 512
    """Hidden width of the 1x1 output head (1x1 conv, ReLU, 1x1 conv to K logits)."""
    conditioning: str = "global"
    """How z_0 enters every layer: 'global' = Linear(720, 2*channels) bias at every position (the
    paper); 'spatial' = a 1x1 conv of z_0's (D, 12, 12) grid, a per-position bias."""
    first_frame_offset: int = 100_000
    """Frames back from x_t to ask the dataset for; must exceed the longest episode so the
    request clamps to the episode's first frame."""
    temperature: float = 1.0
    """Default sampling temperature (logits / T)."""
    bf16: bool = False
    """Run training forward/backward under bfloat16 autocast where bf16 is native (policies/common/precision.py)."""
    optimizer_lr: float = 3e-4
    """Adam learning rate (paper: 3e-4)."""
    optimizer_grad_clip_norm: float = 0.0
    """Gradient clipping norm; 0 disables."""

    normalization_mapping: dict[str, NormalizationMode] = field(default_factory=identity_normalization)
    """No normalization: images are used in [0, 1]."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.conditioning not in CONDITIONING_MODES:
            raise ValueError(f"conditioning must be one of {CONDITIONING_MODES}, got '{self.conditioning}'")
        if self.num_layers < 1 or self.first_kernel % 2 == 0 or self.kernel % 2 == 0:
            raise ValueError("num_layers must be >= 1 and kernel sizes odd")
        if self.first_frame_offset < 1:
            raise ValueError("first_frame_offset must be >= 1")
        if self.temperature <= 0:
            raise ValueError(f"temperature must be > 0, got {self.temperature}")

    @property
    def observation_delta_indices(self) -> list[int]:
        return [-self.first_frame_offset, 0]
