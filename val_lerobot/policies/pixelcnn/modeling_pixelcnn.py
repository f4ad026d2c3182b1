"""The conditional PixelCNN affordance model of VAL as a LeRobot policy plugin (`val_pixelcnn`).

Trained on pairs (x_0, x_t) from the same episode: x_0 is encoded and quantized by a frozen
VQ-VAE (loaded from `config.vqvae_path` and saved inside this checkpoint under `vqvae/`), its
continuous latent z_0 conditions the PixelCNN, and the loss is the cross-entropy of x_t's codes.
`sample_goals` draws goal latents for a batch of initial images at once.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import torch
import torch.nn.functional as F
from torch import Tensor

from lerobot.configs.policies import PreTrainedConfig
from lerobot.policies.pretrained import PreTrainedPolicy

from val_lerobot.constants import LATENT_CODES_0, LATENT_CODES_T
from val_lerobot.errors import UserError
from val_lerobot.policies.common import AtomicSaveMixin, image_batch
from val_lerobot.policies.pixelcnn.configuration_pixelcnn import PixelCNNConfig
from val_lerobot.policies.pixelcnn.gated_pixelcnn import ConditionalGatedPixelCNN
from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy, load_vqvae
from val_lerobot.policies.common.checkpoint import read_config
from val_lerobot.policies.common.device import module_device
from val_lerobot.policies.common.precision import bf16_autocast

VQVAE_SUBDIR = "vqvae"
"""Sub-directory of a PixelCNN checkpoint holding the VQ-VAE it was trained with."""

log = logging.getLogger(__name__)


class PixelCNNPolicy(AtomicSaveMixin, PreTrainedPolicy):
    """p(codes_t | z_0) with a frozen VQ-VAE; not an action policy (select_action raises)."""

    config_class = PixelCNNConfig
    name = "val_pixelcnn"

    def __init__(self, config: PixelCNNConfig, dataset_stats=None, dataset_meta=None, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config: PixelCNNConfig = config
        if config.vqvae_path:
            vqvae = load_vqvae(config.vqvae_path, device="cpu")
        else:
            log.warning("val_pixelcnn: no vqvae_path given; using an untrained VQ-VAE (tests only)")
            vqvae = VQVAEPolicy(VQVAEConfig(device="cpu", image_key=config.image_key))
        vqvae.requires_grad_(False)
        vqvae.eval()
        self.vqvae = vqvae
        vc = vqvae.config
        self.model = ConditionalGatedPixelCNN(
            num_codes=vc.num_embeddings,
            code_dim=vc.embedding_dim,
            grid_size=vc.grid_size,
            channels=config.channels,
            num_layers=config.num_layers,
            first_kernel=config.first_kernel,
            kernel=config.kernel,
            head_channels=config.head_channels,
            conditioning=config.conditioning,
        )

    # ------------------------------------------------------------------ checkpoints
    def _write_extra(self, tmp_dir: Path) -> None:
        self.vqvae.save_pretrained(tmp_dir / VQVAE_SUBDIR)

    @classmethod
    def from_pretrained(cls, pretrained_name_or_path, *, config: PreTrainedConfig | None = None, **kwargs):
        """Load a checkpoint directory or Hub repo; its own `vqvae/` copy replaces the path the
        config was trained with (a Hub repo is fetched whole, as it holds that sub-folder)."""
        path = Path(pretrained_name_or_path)
        if not path.is_dir():
            from huggingface_hub import snapshot_download

            path = Path(snapshot_download(
                repo_id=str(pretrained_name_or_path), revision=kwargs.get("revision"),
                cache_dir=kwargs.get("cache_dir"), token=kwargs.get("token"),
                local_files_only=kwargs.get("local_files_only", False),
            ))
        if config is None:
            config = read_config(path)
        if (path / VQVAE_SUBDIR).is_dir():
            config.vqvae_path = str(path / VQVAE_SUBDIR)
        return super().from_pretrained(path, config=config, **kwargs)

    # ------------------------------------------------------------------ LeRobot API
    def get_optim_params(self) -> dict:
        return self.model.parameters()

    def train(self, mode: bool = True):
        super().train(mode)
        self.vqvae.eval()  # frozen: never augment or track usage
        return self

    def reset(self) -> None:
        pass

    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        raise NotImplementedError("val_pixelcnn is an affordance (goal) model: it predicts no actions")

    def select_action(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        raise NotImplementedError("val_pixelcnn is an affordance (goal) model: it predicts no actions")

    def _autocast(self):
        return bf16_autocast(self.config.bf16, module_device(self))  # where bf16 is native (policies/common/precision.py)

    def _pair_codes(self, batch: dict[str, Tensor]) -> tuple[Tensor, Tensor]:
        """(codes_0, codes_t), each (B, G, G), from cached codes or from (B, 2, 3, S, S) image pairs."""
        G = self.vqvae.config.grid_size
        if LATENT_CODES_0 in batch and LATENT_CODES_T in batch:
            c0, ct = batch[LATENT_CODES_0].long(), batch[LATENT_CODES_T].long()
            for key, c in ((LATENT_CODES_0, c0), (LATENT_CODES_T, ct)):
                if c.ndim != 3 or c.shape[1:] != (G, G):
                    raise UserError(f"batch key '{key}' has shape {tuple(c.shape)}; expected (B, {G}, {G})")
                if int(c.min()) < 0 or int(c.max()) >= self.vqvae.config.num_embeddings:
                    raise UserError(f"batch key '{key}' holds code indices outside [0, {self.vqvae.config.num_embeddings})")
            return c0, ct
        key, S = self.config.image_key, self.vqvae.config.image_size
        if key in batch and batch[key].ndim == 4:
            raise UserError(
                f"batch key '{key}' has shape {tuple(batch[key].shape)}; val_pixelcnn expects (x_0, x_t) "
                f"pairs of shape (B, 2, 3, {S}, {S}) (lerobot-train provides them through the config's "
                f"observation_delta_indices) or the keys '{LATENT_CODES_0}' and '{LATENT_CODES_T}'"
            )
        x = image_batch(batch, key, S, leading_dims=2)
        if x.shape[1] != 2:
            raise UserError(f"batch key '{key}' has {x.shape[1]} frames per sample; expected 2: (x_0, x_t)")
        B = x.shape[0]
        codes = self.vqvae.encode_indices(x.flatten(0, 1)).view(B, 2, G, G)
        return codes[:, 0], codes[:, 1]

    def forward(self, batch: dict[str, Tensor]) -> tuple[Tensor, dict]:
        """Cross-entropy of x_t's codes given z_0; also reports it in bits per code."""
        codes_0, codes_t = self._pair_codes(batch)
        z0 = self.vqvae.indices_to_grid(codes_0)  # (B, D, G, G), continuous
        with self._autocast():
            logits = self.model(codes_t, z0)  # (B, K, G, G)
        loss = F.cross_entropy(logits.float(), codes_t)
        return loss, {"nll_bits_per_code": loss.item() / math.log(2)}

    # ------------------------------------------------------------------ sampling
    @torch.no_grad()
    def sample_goals(
        self,
        images: Tensor | None = None,
        *,
        codes_0: Tensor | None = None,
        num_samples: int = 1,
        temperature: float | None = None,
        seed: int | None = None,
        generator: torch.Generator | None = None,
        naive: bool = False,
    ) -> dict[str, Tensor]:
        """Goals for a batch of initial images (or their codes), all sampled at once.

        Args:
            images: (B, 3, S, S) float in [0, 1] or uint8 initial frames x_0.
            codes_0: (B, G, G) code indices of x_0 instead of images.
            num_samples: goals per initial image; output rows are grouped by image
                (row b * num_samples + k is the k-th goal of image b).
            temperature: logits are divided by it; default `config.temperature`.
            seed / generator: make the draw reproducible (a seed builds a fresh generator).
            naive: use the reference sampler (one full pass per position; slow).

        Returns:
            {"codes": (B*num_samples, G, G) int64, "z": (B*num_samples, D*G*G) float32}.
        """
        if (images is None) == (codes_0 is None):
            raise ValueError("give exactly one of images or codes_0")
        if codes_0 is None:
            codes_0 = self.vqvae.encode_indices(images)
        codes_0 = codes_0.to(module_device(self))  # cached codes come from the CPU
        if generator is None and seed is not None:
            generator = torch.Generator(device=codes_0.device).manual_seed(seed)
        t = self.config.temperature if temperature is None else temperature
        z0 = self.vqvae.indices_to_grid(codes_0.long()).repeat_interleave(num_samples, dim=0)
        was_training = self.model.training
        self.model.eval()
        try:
            sampler = self.model.sample_naive if naive else self.model.sample
            codes, _ = sampler(z0, temperature=t, generator=generator)
        finally:
            self.model.train(was_training)
        return {"codes": codes, "z": self.vqvae.indices_to_latent(codes)}
