"""CCRIG's context-conditioned VAE as a LeRobot policy plugin (`val_ccvae`).

Per pair (x_0, x_t) of one episode, with c = f(x_0) deterministic and q(z | x_t, x_0) Gaussian:
    loss = ||x_t - g(z, c)||^2 + beta KL(q || N(0, I)) + w_c ||x_0 - g_c(c)||^2,
squared errors summed over pixels, everything averaged over the batch (negative ELBO up to
constants, plus the context reconstruction term). Goals: z ~ N(0, I), image g(z, c(x_0)).
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from lerobot.policies.pretrained import PreTrainedPolicy

from val_lerobot.errors import UserError
from val_lerobot.policies.ccvae.configuration_ccvae import CCVAEConfig
from val_lerobot.policies.common import AtomicSaveMixin, image_batch
from val_lerobot.policies.common.device import module_device
from val_lerobot.policies.common.precision import bf16_autocast


class ConvEncoder(nn.Module):
    """(B, in_ch, S, S) -> (B, out_dim): three 4x4 stride-2 convs, then a linear layer."""

    def __init__(self, in_ch: int, channels: tuple[int, int, int], image_size: int, out_dim: int):
        super().__init__()
        c1, c2, c3 = channels
        self.net = nn.Sequential(
            nn.Conv2d(in_ch, c1, 4, 2, 1), nn.ReLU(),
            nn.Conv2d(c1, c2, 4, 2, 1), nn.ReLU(),
            nn.Conv2d(c2, c3, 4, 2, 1), nn.ReLU(),
            nn.Flatten(),
            nn.Linear(c3 * (image_size // 8) ** 2, out_dim),
        )

    def forward(self, x: Tensor) -> Tensor:
        return self.net(x - 0.5)


class ConvDecoder(nn.Module):
    """(B, in_dim) -> (B, 3, S, S): a linear layer to (c3, S/8, S/8), three 4x4 transposed convs."""

    def __init__(self, in_dim: int, channels: tuple[int, int, int], image_size: int):
        super().__init__()
        c1, c2, c3 = channels
        self.c3, self.s = c3, image_size // 8
        self.fc = nn.Linear(in_dim, c3 * self.s * self.s)
        self.net = nn.Sequential(
            nn.ReLU(),
            nn.ConvTranspose2d(c3, c2, 4, 2, 1), nn.ReLU(),
            nn.ConvTranspose2d(c2, c1, 4, 2, 1), nn.ReLU(),
            nn.ConvTranspose2d(c1, 3, 4, 2, 1),
        )

    def forward(self, h: Tensor) -> Tensor:
        return self.net(self.fc(h).view(-1, self.c3, self.s, self.s)) + 0.5


class CCVAE(nn.Module):
    def __init__(self, cfg: CCVAEConfig):
        super().__init__()
        ch, S = tuple(cfg.channels), cfg.image_size
        self.cfg = cfg
        self.context_encoder = ConvEncoder(3, ch, S, cfg.context_dim)
        self.posterior = ConvEncoder(6, ch, S, 2 * cfg.latent_dim)  # q(z | x_t, x_0): mu, log sigma^2
        self.decoder = ConvDecoder(cfg.latent_dim + cfg.context_dim, ch, S)
        self.context_decoder = ConvDecoder(cfg.context_dim, ch, S)


class CCVAEPolicy(AtomicSaveMixin, PreTrainedPolicy):
    """Context-conditioned VAE; not an action policy (select_action raises)."""

    config_class = CCVAEConfig
    name = "val_ccvae"

    def __init__(self, config: CCVAEConfig, dataset_stats=None, dataset_meta=None, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config: CCVAEConfig = config
        self.model = CCVAE(config)

    def get_optim_params(self) -> dict:
        return self.parameters()

    def reset(self) -> None:
        pass

    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        raise NotImplementedError("val_ccvae is a goal model: it predicts no actions")

    def select_action(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        raise NotImplementedError("val_ccvae is a goal model: it predicts no actions")

    def _autocast(self):
        return bf16_autocast(self.config.bf16, module_device(self))  # where bf16 is native (policies/common/precision.py)

    def _pairs(self, batch: dict[str, Tensor]) -> tuple[Tensor, Tensor]:
        key, S = self.config.image_key, self.config.image_size
        if key in batch and batch[key].ndim == 4:
            raise UserError(
                f"batch key '{key}' has shape {tuple(batch[key].shape)}; val_ccvae expects (x_0, x_t) pairs "
                f"of shape (B, 2, 3, {S}, {S}) (lerobot-train provides them through observation_delta_indices)"
            )
        x = image_batch(batch, key, S, leading_dims=2)
        if x.shape[1] != 2:
            raise UserError(f"batch key '{key}' has {x.shape[1]} frames per sample; expected 2: (x_0, x_t)")
        return x[:, 0], x[:, 1]

    def forward(self, batch: dict[str, Tensor]) -> tuple[Tensor, dict]:
        x0, xt = self._pairs(batch)
        m = self.model
        with self._autocast():
            c = m.context_encoder(x0)
            mu, log_sigma2 = m.posterior(torch.cat([xt, x0], dim=1)).float().chunk(2, dim=1)
            z = mu + torch.randn_like(mu) * torch.exp(0.5 * log_sigma2)  # reparameterisation
            xt_hat = m.decoder(torch.cat([z, c.float()], dim=1))
            x0_hat = m.context_decoder(c)
        recon = (xt_hat.float() - xt).pow(2).flatten(1).sum(1).mean()
        context_recon = (x0_hat.float() - x0).pow(2).flatten(1).sum(1).mean()
        kld = 0.5 * (mu.pow(2) + log_sigma2.exp() - 1 - log_sigma2).sum(1).mean()  # KL(N(mu, s^2) || N(0, 1))
        loss = recon + self.config.beta * kld + self.config.context_recon_weight * context_recon
        n_pix = xt[0].numel()
        return loss, {
            "recon_mse": recon.item() / n_pix,
            "context_recon_mse": context_recon.item() / n_pix,
            "kld": kld.item(),
        }

    @torch.no_grad()
    def context(self, images: Tensor) -> Tensor:
        """Initial images (B, 3, S, S) -> context codes c (B, context_dim)."""
        x = image_batch({self.config.image_key: images}, self.config.image_key, self.config.image_size)
        return self.model.context_encoder(x.to(next(self.parameters()).device))

    @torch.no_grad()
    def encode(self, images: Tensor, initial_images: Tensor) -> Tensor:
        """Goal latent (mu of q(z | x_t, x_0), c(x_0)) of frames x_t given x_0: (B, goal_dim)."""
        k, S = self.config.image_key, self.config.image_size
        device = module_device(self)  # frames come from the CPU (the simulator)
        xt = image_batch({k: images}, k, S).to(device)
        x0 = image_batch({k: initial_images}, k, S).to(device)
        mu, _ = self.model.posterior(torch.cat([xt, x0], dim=1)).chunk(2, dim=1)
        return torch.cat([mu, self.model.context_encoder(x0)], dim=1)

    def encoder_hash(self) -> str:
        """SHA-256 over the image size, the device type and the weights `encode` uses (posterior and context
        encoder): identifies which CVAE produced a cache of latents (datasets/latent_cache.py: cached_z)."""
        import hashlib

        h = hashlib.sha256(repr((self.config.image_size, self.config.goal_dim, module_device(self).type)).encode())
        state = {**self.model.posterior.state_dict(prefix="posterior."),
                 **self.model.context_encoder.state_dict(prefix="context_encoder.")}
        for name in sorted(state):
            h.update(name.encode())
            h.update(state[name].detach().cpu().float().contiguous().numpy().tobytes())
        return h.hexdigest()

    @torch.no_grad()
    def decode(self, goal: Tensor) -> Tensor:
        """Goal latents (B, goal_dim) -> images (B, 3, S, S) in [0, 1]."""
        return self.model.decoder(goal.to(module_device(self))).clamp(0, 1)

    @torch.no_grad()
    def sample_goals(
        self,
        images: Tensor,
        *,
        num_samples: int = 1,
        temperature: float = 1.0,
        seed: int | None = None,
        generator: torch.Generator | None = None,
    ) -> dict[str, Tensor]:
        """z ~ N(0, temperature^2 I) per goal, decoded with c(x_0); rows grouped by initial image.

        Returns {"z": (B*num_samples, goal_dim) = (z, c), "images": (B*num_samples, 3, S, S)}.
        """
        if generator is None and seed is not None:
            generator = torch.Generator().manual_seed(seed)
        c = self.context(images).repeat_interleave(num_samples, dim=0)
        z = temperature * torch.randn(c.shape[0], self.config.latent_dim, generator=generator).to(c.device)
        goal = torch.cat([z, c], dim=1)
        return {"z": goal, "images": self.decode(goal)}
