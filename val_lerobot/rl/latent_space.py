"""The latent space the policy acts in, and the goal sampler over it: VAL's or CCRIG's.

- VAL: z = the VQ-VAE's continuous quantized latent of a frame (720-d); goals from the
  conditional PixelCNN given the scene's first frame.
- CCRIG: z = (mu of the CVAE posterior q(z | x_t, x_0), context c(x_0)); goals from the CVAE's
  prior N(0, I) with the context of the scene's first frame.

Both encode a frame *given the episode's first frame* x_0 (VAL ignores it), so the RL code never
asks which one it has.
"""

from __future__ import annotations

from torch import Tensor

from val_lerobot.errors import UserError


class VQLatents:
    """VQ-VAE latents; goals from the PixelCNN (None: no goal sampler)."""

    name = "vqvae"

    def __init__(self, vqvae, pixelcnn=None):
        self.vqvae, self.pixelcnn = vqvae, pixelcnn
        self.latent_dim = vqvae.config.latent_dim

    def encode(self, images: Tensor, initial: Tensor | None = None) -> Tensor:
        """(B, 3, H, W) frames -> z (B, 720); `initial` is not needed."""
        return self.vqvae.encode(images)

    def sample_goals(self, initial: Tensor, num_samples: int, seed: int) -> Tensor:
        """(B*num_samples, 720) goals for B first frames (B, 3, H, W), grouped by frame."""
        if self.pixelcnn is None:
            raise UserError("no affordance model to sample goals from (afford.model=pixelcnn)")
        codes = self.vqvae.encode_indices(initial)
        return self.pixelcnn.sample_goals(codes_0=codes.long(), num_samples=num_samples, seed=seed)["z"]

    def decode(self, z: Tensor) -> Tensor:
        return self.vqvae.decode(z)


class CVAELatents:
    """CCRIG: the context-conditioned VAE is both the representation and the goal sampler."""

    name = "ccvae"

    def __init__(self, ccvae):
        self.ccvae = ccvae
        self.latent_dim = ccvae.config.goal_dim

    def encode(self, images: Tensor, initial: Tensor | None = None) -> Tensor:
        """(B, 3, H, W) frames given the episode's first frame `initial` ((3, H, W) or (B, 3, H, W))."""
        if initial is None:
            raise UserError("CCRIG latents need the episode's first frame (the CVAE's context)")
        if initial.ndim == 3:
            initial = initial[None]
        if initial.shape[0] == 1 and images.shape[0] != 1:
            initial = initial.expand(images.shape[0], -1, -1, -1)
        return self.ccvae.encode(images, initial)

    def sample_goals(self, initial: Tensor, num_samples: int, seed: int) -> Tensor:
        return self.ccvae.sample_goals(initial, num_samples=num_samples, seed=seed)["z"]

    def decode(self, z: Tensor) -> Tensor:
        return self.ccvae.decode(z)
