"""The VQ-VAE of VAL as a LeRobot policy plugin (`val_vqvae`).

x (B, 3, 48, 48) in [0, 1] --encoder--> z_e (B, 5, 12, 12) --nearest code--> z_q, indices (B, 12, 12)
--decoder--> x_hat. Loss (van den Oord et al. 2017, eq. 3):
    ||x - x_hat||^2 + ||sg(z_e) - z_q||^2 + beta ||z_e - sg(z_q)||^2,
with the straight-through estimator z_e + sg(z_q - z_e) carrying decoder gradients to the encoder.
The latent used downstream is `z = z_q.flatten(1)`: 720 floats, channel-first (D, H, W) order.
"""

from __future__ import annotations

from pathlib import Path

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from lerobot.policies.pretrained import PreTrainedPolicy

from val_lerobot.errors import UserError
from val_lerobot.policies.common import AtomicSaveMixin, image_batch
from val_lerobot.policies.vqvae.augment import color_jitter, random_resized_crop
from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
from val_lerobot.policies.common.checkpoint import read_config
from val_lerobot.policies.common.device import module_device
from val_lerobot.policies.common.precision import bf16_autocast


ENCODE_CHUNK = 256
"""Frames per encoder call inside `encode_indices` (a cache-friendly size on this CPU)."""


class ResidualStack(nn.Module):
    """`n` blocks of x + conv1x1(relu(conv3x3(relu(x)))), then a final ReLU."""

    def __init__(self, channels: int, bottleneck: int, n: int):
        super().__init__()
        self.blocks = nn.ModuleList(
            nn.Sequential(
                nn.ReLU(),
                nn.Conv2d(channels, bottleneck, 3, padding=1, bias=False),
                nn.ReLU(),
                nn.Conv2d(bottleneck, channels, 1, bias=False),
            )
            for _ in range(n)
        )

    def forward(self, x: Tensor) -> Tensor:
        for block in self.blocks:
            x = x + block(x)
        return F.relu(x)


class Encoder(nn.Module):
    """(B, 3, S, S) -> (B, D, S/4, S/4): two 4x4 stride-2 convs, a 3x3 conv, residuals, 1x1 to D."""

    def __init__(self, cfg: VQVAEConfig):
        super().__init__()
        c1, c2 = cfg.first_channels, cfg.hidden_channels
        self.net = nn.Sequential(
            nn.Conv2d(3, c1, 4, stride=2, padding=1),
            nn.ReLU(),
            nn.Conv2d(c1, c2, 4, stride=2, padding=1),
            nn.ReLU(),
            nn.Conv2d(c2, c2, 3, padding=1),
            ResidualStack(c2, cfg.residual_channels, cfg.num_residual_layers),
            nn.Conv2d(c2, cfg.embedding_dim, 1),
        )

    def forward(self, x: Tensor) -> Tensor:
        return self.net(x)


class Decoder(nn.Module):
    """(B, D, S/4, S/4) -> (B, 3, S, S): 3x3 conv, residuals, two 4x4 stride-2 transposed convs."""

    def __init__(self, cfg: VQVAEConfig):
        super().__init__()
        c1, c2 = cfg.first_channels, cfg.hidden_channels
        self.net = nn.Sequential(
            nn.Conv2d(cfg.embedding_dim, c2, 3, padding=1),
            ResidualStack(c2, cfg.residual_channels, cfg.num_residual_layers),
            nn.ConvTranspose2d(c2, c1, 4, stride=2, padding=1),
            nn.ReLU(),
            nn.ConvTranspose2d(c1, 3, 4, stride=2, padding=1),
        )

    def forward(self, z: Tensor) -> Tensor:
        return self.net(z)


class VectorQuantizer(nn.Module):
    """Nearest-neighbour codebook lookup with codebook and commitment losses (no EMA)."""

    def __init__(self, num_embeddings: int, embedding_dim: int, commitment_cost: float):
        super().__init__()
        self.K, self.D = num_embeddings, embedding_dim
        self.commitment_cost = commitment_cost
        self.codebook = nn.Embedding(num_embeddings, embedding_dim)
        self.codebook.weight.data.uniform_(-1.0 / num_embeddings, 1.0 / num_embeddings)

    def indices(self, z_e: Tensor, chunk: int = 512) -> Tensor:
        """(B, D, H, W) -> (B, H, W) int64 index of the nearest code (squared L2).

        argmin_k ||z - e_k||^2 = argmin_k (||e_k||^2 - 2 z.e_k): one addmm per chunk of rows,
        the (rows, K) distance block kept small enough to stay in cache.
        """
        B, D, H, W = z_e.shape
        flat = z_e.permute(0, 2, 3, 1).reshape(-1, D).float()  # (B*H*W, D)
        e = self.codebook.weight.float()  # (K, D)
        e_sq, e_t = e.pow(2).sum(1), e.t()
        out = torch.empty(flat.shape[0], dtype=torch.long, device=flat.device)
        for i in range(0, flat.shape[0], chunk):
            out[i : i + chunk] = torch.addmm(e_sq, flat[i : i + chunk], e_t, alpha=-2).argmin(1)
        return out.view(B, H, W)

    def lookup(self, indices: Tensor) -> Tensor:
        """(B, H, W) int64 -> (B, D, H, W) code vectors."""
        return self.codebook(indices).permute(0, 3, 1, 2).contiguous()

    def forward(self, z_e: Tensor) -> tuple[Tensor, Tensor, Tensor, Tensor]:
        """Returns (z_q with straight-through gradient, indices, codebook loss, commitment loss)."""
        idx = self.indices(z_e)
        z_q = self.lookup(idx)
        z_e32 = z_e.float()
        codebook_loss = F.mse_loss(z_q, z_e32.detach())
        commitment_loss = F.mse_loss(z_e32, z_q.detach())
        z_st = z_e32 + (z_q - z_e32).detach()  # straight-through: forward z_q, backward identity
        return z_st, idx, codebook_loss, commitment_loss


class VQVAE(nn.Module):
    """Encoder, quantizer, decoder; images in [0, 1], centred to [-0.5, 0.5] inside."""

    def __init__(self, cfg: VQVAEConfig):
        super().__init__()
        self.cfg = cfg
        self.encoder = Encoder(cfg)
        self.quantizer = VectorQuantizer(cfg.num_embeddings, cfg.embedding_dim, cfg.commitment_cost)
        self.decoder = Decoder(cfg)

    def encode_continuous(self, x: Tensor) -> Tensor:
        """Pre-quantization z_e: (B, 3, S, S) in [0, 1] -> (B, D, G, G)."""
        # Note: inputs centred to [-0.5, 0.5] (docs/paper_deviations.md).
        # channels-last activations: oneDNN's fast conv layout on CPU (same values)
        return self.encoder((x - 0.5).contiguous(memory_format=torch.channels_last))

    def decode(self, z_q: Tensor) -> Tensor:
        """(B, D, G, G) code vectors (or (B, D*G*G) flat) -> (B, 3, S, S) reconstruction in ~[0, 1]."""
        if z_q.ndim == 2:
            G = self.cfg.grid_size
            z_q = z_q.view(z_q.shape[0], self.cfg.embedding_dim, G, G)
        return self.decoder(z_q.contiguous(memory_format=torch.channels_last)) + 0.5


class VQVAEPolicy(AtomicSaveMixin, PreTrainedPolicy):
    """VQ-VAE trained on camera frames; not an action policy (select_action raises).

    API for the rest of VAL: `encode(images) -> z (B, 720)`, `encode_indices(images) -> (B, 12, 12)`,
    `indices_to_latent(indices) -> z`, `decode(z) -> images`, `codebook_usage()`.
    """

    config_class = VQVAEConfig
    name = "val_vqvae"

    def __init__(self, config: VQVAEConfig, dataset_stats=None, dataset_meta=None, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config: VQVAEConfig = config
        self.model = VQVAE(config)
        # Running usage fraction per code (decayed each training step): dead-code tracking.
        self.register_buffer("code_usage", torch.full((config.num_embeddings,), 1.0 / config.num_embeddings))
        self.augment_generator: torch.Generator | None = None
        """Optional generator for the training augmentations (tests set it for determinism)."""

    # ------------------------------------------------------------------ LeRobot API
    def get_optim_params(self) -> dict:
        return self.parameters()

    def reset(self) -> None:
        pass

    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        raise NotImplementedError("val_vqvae is a representation model: it predicts no actions")

    def select_action(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        raise NotImplementedError("val_vqvae is a representation model: it predicts no actions")

    def _autocast(self):
        return bf16_autocast(self.config.bf16, module_device(self))  # where bf16 is native (policies/common/precision.py)

    def augment(self, x: Tensor) -> Tensor:
        """The paper's colour jitter then random resized crop, per sample."""
        c, g = self.config, self.augment_generator
        x = color_jitter(x, c.brightness, c.contrast, c.saturation, c.hue, generator=g)
        return random_resized_crop(x, c.crop_scale, c.crop_ratio, generator=g)

    def forward(self, batch: dict[str, Tensor]) -> tuple[Tensor, dict]:
        """Training loss on `batch[image_key]`; augments in training mode."""
        x = image_batch(batch, self.config.image_key, self.config.image_size)
        if self.training and self.config.augment:
            x = self.augment(x)
        with self._autocast():
            z_e = self.model.encode_continuous(x)
        z_q, idx, codebook_loss, commitment_loss = self.model.quantizer(z_e)
        with self._autocast():
            x_hat = self.model.decode(z_q)
        recon_loss = F.mse_loss(x_hat.float(), x)
        loss = recon_loss + codebook_loss + self.config.commitment_cost * commitment_loss
        usage = self._batch_usage(idx)
        if self.training:
            with torch.no_grad():
                d = self.config.usage_decay
                self.code_usage.mul_(d).add_((1 - d) * usage)
        return loss, {
            "recon_loss": recon_loss.item(),
            "codebook_loss": codebook_loss.item(),
            "commitment_loss": commitment_loss.item(),
            "perplexity": self._perplexity(usage),
            "codes_used": int((usage > 0).sum()),
            "dead_codes": self.dead_codes(),
        }

    # ------------------------------------------------------------------ representation API
    def _batch_usage(self, idx: Tensor) -> Tensor:
        counts = torch.bincount(idx.flatten(), minlength=self.config.num_embeddings).float()
        return counts / counts.sum()

    @staticmethod
    def _perplexity(usage: Tensor) -> float:
        """exp(entropy) of a code-usage distribution: 1 = one code, K = all codes equally."""
        p = usage[usage > 0]
        return float(torch.exp(-(p * p.log()).sum()))

    def dead_codes(self) -> int:
        """Codes whose running usage fraction fell below `dead_code_threshold`."""
        return int((self.code_usage < self.config.dead_code_threshold).sum())

    def codebook_usage(self, indices: Tensor | None = None) -> dict[str, float]:
        """Perplexity and dead codes, of `indices` if given, else of the running usage."""
        usage = self._batch_usage(indices) if indices is not None else self.code_usage / self.code_usage.sum()
        dead = int((usage == 0).sum()) if indices is not None else self.dead_codes()
        return {"perplexity": self._perplexity(usage), "dead_codes": dead}

    def _images(self, images: Tensor) -> Tensor:
        return image_batch({self.config.image_key: images}, self.config.image_key, self.config.image_size)

    @torch.no_grad()
    def encode_indices(self, images: Tensor) -> Tensor:
        """Images (B, 3, S, S) float in [0, 1] or uint8 (CHW/HWC) -> code indices (B, G, G) int64.

        Large batches are encoded ENCODE_CHUNK frames at a time: the activations of 256 frames
        stay in cache, and chunking 512 frames this way was 1.3x faster here (docs/benchmarks.md).
        """
        x = self._images(images).to(self.code_usage.device)
        out = []
        for i in range(0, max(len(x), 1), ENCODE_CHUNK):
            with self._autocast():
                z_e = self.model.encode_continuous(x[i : i + ENCODE_CHUNK])
            out.append(self.model.quantizer.indices(z_e))
        return out[0] if len(out) == 1 else torch.cat(out)

    @torch.no_grad()
    def encode(self, images: Tensor) -> Tensor:
        """Images -> continuous quantized latent z (B, D*G*G) = (B, 720)."""
        return self.indices_to_latent(self.encode_indices(images))

    def indices_to_latent(self, indices: Tensor) -> Tensor:
        """Code indices (B, G, G) -> z (B, D*G*G), channel-first flattening of (D, G, G)."""
        return self.model.quantizer.lookup(indices).flatten(1)

    def indices_to_grid(self, indices: Tensor) -> Tensor:
        """Code indices (B, G, G) -> code vectors (B, D, G, G)."""
        return self.model.quantizer.lookup(indices)

    @torch.no_grad()
    def decode(self, z: Tensor) -> Tensor:
        """z (B, 720) or (B, D, G, G) -> images (B, 3, S, S) clamped to [0, 1]."""
        with self._autocast():
            return self.model.decode(z.to(self.code_usage.device)).float().clamp(0, 1)

    @torch.no_grad()
    def reconstruct(self, images: Tensor) -> Tensor:
        """Encode, quantize, decode."""
        return self.decode(self.encode(images))

    def encoder_hash(self) -> str:
        """SHA-256 over the config's architecture and the encoder + codebook weights.

        Identifies which encoder produced a latent cache (val_lerobot.datasets.latent_cache).
        """
        import hashlib

        h = hashlib.sha256()
        c = self.config
        h.update(repr((c.image_size, c.num_embeddings, c.embedding_dim, c.first_channels,
                       c.hidden_channels, c.residual_channels, c.num_residual_layers)).encode())
        state = {**self.model.encoder.state_dict(prefix="encoder."),
                 **self.model.quantizer.state_dict(prefix="quantizer.")}
        for name in sorted(state):
            h.update(name.encode())
            h.update(state[name].detach().cpu().float().contiguous().numpy().tobytes())
        return h.hexdigest()


def load_vqvae(path: str | Path, device: str | None = None) -> VQVAEPolicy:
    """Load a saved `val_vqvae` checkpoint directory, with a clear error if it is not one."""
    path = Path(path)
    if not (path / "config.json").is_file() or not (path / "model.safetensors").is_file():
        raise UserError(
            f"'{path}' is not a val_vqvae checkpoint: expected config.json and model.safetensors in it "
            "(a directory written by save_pretrained, e.g. <run>/checkpoints/last/pretrained_model)"
        )
    cfg = read_config(path)
    if not isinstance(cfg, VQVAEConfig):
        raise UserError(f"'{path}/config.json' is a '{cfg.type}' checkpoint; expected type val_vqvae")
    if device is not None:
        cfg.device = device
    return VQVAEPolicy.from_pretrained(path, config=cfg)
