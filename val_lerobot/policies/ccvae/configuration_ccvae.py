"""Configuration of CCRIG's context-conditioned VAE baseline (`--policy.type=val_ccvae`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs.policies import PreTrainedConfig
from lerobot.configs.types import NormalizationMode

from val_lerobot.constants import IMAGE_SIZE, OBS_IMAGE
from val_lerobot.policies.common.config import ImageModelConfigMixin, identity_normalization


@PreTrainedConfig.register_subclass("val_ccvae")
@dataclass
class CCVAEConfig(ImageModelConfigMixin, PreTrainedConfig):
    """CC-VAE (Nair et al. 2019): q(z | x_t, x_0), p(x_t | z, c(x_0)), prior N(0, I).

    Trained on the same (x_0, x_t) pairs as the PixelCNN (same delta-index trick under
    lerobot-train). Goals for a scene: z ~ N(0, I) decoded with the scene's context c(x_0).
    Note: the layer sizes, beta and the context term weight are ours (docs/paper_deviations.md).
    """

    image_key: str = OBS_IMAGE
    """Batch key of the camera frames (x_0 and x_t are taken from it)."""
    image_size: int = IMAGE_SIZE
    """Square input size in pixels (multiple of 8)."""
    latent_dim: int = 16
    """Dimension of the stochastic latent z."""
    context_dim: int = 16
    """Dimension of the deterministic context code c(x_0)."""
    channels: tuple[int, int, int] = (32, 64, 128)
    """Channels of the three stride-2 4x4 convs (decoder mirrors them)."""
    beta: float = 1.0
    """Weight of KL(q(z|x_t,x_0) || N(0,I)) against the summed squared reconstruction error."""
    context_recon_weight: float = 1.0
    """Weight of reconstructing x_0 from c alone (keeps the context informative)."""
    first_frame_offset: int = 100_000
    """Frames back from x_t to ask the dataset for (clamps to the episode's first frame)."""
    bf16: bool = False
    """Run training forward/backward under bfloat16 autocast where bf16 is native (policies/common/precision.py)."""
    optimizer_lr: float = 1e-3
    """Adam learning rate."""
    optimizer_grad_clip_norm: float = 0.0
    """Gradient clipping norm; 0 disables."""

    normalization_mapping: dict[str, NormalizationMode] = field(default_factory=identity_normalization)
    """No normalization: images are used in [0, 1]."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.image_size % 8 != 0:
            raise ValueError(f"image_size must be a multiple of 8 (three stride-2 convs), got {self.image_size}")
        if self.latent_dim < 1 or self.context_dim < 1 or self.beta < 0:
            raise ValueError("latent_dim and context_dim must be >= 1 and beta >= 0")

    @property
    def goal_dim(self) -> int:
        """Size of the goal latent (z, c) the CCRIG policy is conditioned on."""
        return self.latent_dim + self.context_dim

    @property
    def observation_delta_indices(self) -> list[int]:
        return [-self.first_frame_offset, 0]
