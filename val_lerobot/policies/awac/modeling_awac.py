"""Goal-conditioned AWAC (`val_awac`): Gaussian policy pi(a | z, z_g), twin critics Q(z, a, z_g).

The loss is composed of small functions below (`bellman_target`, `critic_loss`,
`advantage_weights`, `policy_loss`); `AWACPolicy.loss_terms` holds the whole update on one screen.
One `backward()` of `loss = L_Q + L_pi` trains both: the two terms touch disjoint parameters
(the target and the advantage weights are computed under `torch.no_grad()`), so this equals the
two separate optimiser steps of the authors' code, which both use the pre-update critics.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping

import torch
from torch import Tensor, nn

from lerobot.policies.pretrained import PreTrainedPolicy

from val_lerobot.constants import (
    ACTION,
    DONE,
    GOAL_IMAGE,
    GOAL_LATENT,
    NEXT_OBS_LATENT,
    OBS_LATENT,
    REWARD,
)
from val_lerobot.errors import UserError
from val_lerobot.policies.awac.configuration_awac import AWACConfig
from val_lerobot.policies.common import AtomicSaveMixin, check_finite
from val_lerobot.policies.common.checkpoint import model_folder, read_config
from val_lerobot.policies.common.precision import bf16_autocast, use_bf16

LOG_2PI = math.log(2.0 * math.pi)

ENCODER_SUBDIRS = {"val_vqvae": "vqvae", "val_ccvae": "ccvae"}
"""Sub-folder of a saved policy that holds the copy of its image encoder, per encoder type."""


POLICY_TARGET_ACTION = "action.policy_target"
"""Optional batch key (B, A): the actions the policy's loss clones instead of ACTION (the critics
always learn from ACTION); online.prior_actions=offline_policy puts the offline policy's mean there."""


def float32_region(device: torch.device | str = "cpu"):
    """Turn autocast off on `device`'s kind (cpu or cuda): small output heads and all loss arithmetic stay
    in float32."""
    return torch.autocast(getattr(device, "type", None) or torch.device(device).type, enabled=False)


# ============================================================================ the math


def gaussian_log_prob(a: Tensor, mu: Tensor, log_std: Tensor) -> Tensor:
    """log N(a; mu, diag(exp(log_std)^2)) summed over action dims: (B, A) -> (B,)."""
    return (-0.5 * ((a - mu) * torch.exp(-log_std)) ** 2 - log_std - 0.5 * LOG_2PI).sum(-1)


def sample_gaussian(mu: Tensor, log_std: Tensor) -> Tensor:
    """a = mu + sigma * eps, eps ~ N(0, I)."""
    return mu + torch.randn_like(mu) * log_std.exp()


def bellman_target(reward: Tensor, done: Tensor, min_q_next_target: Tensor, discount: float) -> Tensor:
    """y = r + gamma (1 - d) min_j Qbar_j(s', a'). Call under no_grad."""
    return reward + discount * (1.0 - done) * min_q_next_target


def critic_loss(q: Tensor, y: Tensor) -> Tensor:
    """Sum over the twins of each one's mean squared TD error: q (2, B), y (B,) -> scalar."""
    return ((q - y) ** 2).mean(dim=1).sum()


def advantage_weights(advantage: Tensor, beta: float, clip: float | None) -> Tensor:
    """w = B * softmax_batch(min(A, clip) / beta): (B,) -> (B,), mean 1. Call under no_grad.

    The weighting choices, stated here: the advantage A itself (in Q units) is clipped from above
    at `clip` before dividing by beta (no lower clip); the normalisation is a softmax over the
    batch (not a per-sample exp), rescaled by the batch size so that the weights average to one.
    """
    score = advantage if clip is None else advantage.clamp(max=clip)
    return torch.softmax(score / beta, dim=0) * score.shape[0]


def policy_loss(log_pi: Tensor, weights: Tensor) -> Tensor:
    """L_pi = -E[w log pi(a | s)]; no entropy term."""
    return -(weights * log_pi).mean()


# ============================================================================ networks


def _uniform_(w: Tensor, fan_in: int) -> None:
    bound = 1.0 / math.sqrt(fan_in)  # the default init of nn.Linear (weights and biases)
    nn.init.uniform_(w, -bound, bound)


class GridTrunk(nn.Module):
    """s = [z, z_g] (B, 2 C G G) -> features (B, F): the two latents as (C, G, G) code grids stacked on
    the channel axis, 3x3 convolutions with ReLU (the second one strided by 2), a linear layer, ReLU.

    The paper's MLP reads the flat vector, so it must learn "a handle at cell (i, j)" once per
    cell; a convolution shares that across the grid, which is what a new scene's layout needs.
    """

    def __init__(self, channels: int, side: int, conv_channels: list[int], features: int):
        super().__init__()
        layers: list[nn.Module] = []
        width, size = 2 * channels, side
        for i, out in enumerate(conv_channels):
            stride = 2 if i == 1 else 1
            layers += [nn.Conv2d(width, out, 3, stride=stride, padding=1), nn.ReLU()]
            width, size = out, (size - 1) // stride + 1
        self.convs = nn.Sequential(*layers)
        self.linear = nn.Linear(width * size * size, features)
        self.grid = (2 * channels, side, side)

    def forward(self, s: Tensor) -> Tensor:
        # z and z_g are each a channel-first flattened (C, G, G) grid, so [z, z_g] is a (2C, G, G) one.
        h = self.convs(s.view(s.shape[0], *self.grid))
        return torch.relu(self.linear(h.flatten(1)))


def make_trunk(config: AWACConfig) -> GridTrunk | None:
    """The first layers reading s = [z, z_g] per config.trunk (None: the MLP reads s itself); the MLP
    after them reads config.trunk_width numbers."""
    c = config
    if c.trunk == "conv":
        return GridTrunk(c.grid_channels, c.grid_side, list(c.conv_channels), c.conv_features)
    return None


class GaussianPolicy(nn.Module):
    """pi(a | s) = N(mu(s), diag(sigma^2)): mu an MLP (after an optional `grid` trunk, which maps s to
    `obs_dim` features), log sigma one learned vector, clamped."""

    def __init__(self, obs_dim: int, action_dim: int, hidden: list[int], log_std_min: float,
                 log_std_max: float, log_std_init: float, grid: GridTrunk | None = None):
        super().__init__()
        self.grid = grid
        layers: list[nn.Module] = []
        width = obs_dim
        for h in hidden:
            layers += [nn.Linear(width, h), nn.ReLU()]
            width = h
        self.trunk = nn.Sequential(*layers)
        self.mean_head = nn.Linear(width, action_dim)
        self.log_std = nn.Parameter(torch.full((action_dim,), float(log_std_init)))
        self.log_std_min, self.log_std_max = log_std_min, log_std_max

    def forward(self, s: Tensor) -> tuple[Tensor, Tensor]:
        """s (B, 2D) -> mu (B, A) float32, log_std (A,) clamped to [min, max]."""
        h = self.trunk(s if self.grid is None else self.grid(s))
        with float32_region(h.device):  # Note: a 4-wide head costs nothing in float32 and keeps mu unrounded
            mu = self.mean_head(h.float())
        return mu, self.log_std.clamp(self.log_std_min, self.log_std_max)


class TwinQ(nn.Module):
    """Q_1 and Q_2 as one batched computation: each layer's weights are stacked on an axis of 2.

    Layer 1 is split into an observation and an action part, s @ W_s + a @ W_a + b, and W_s of both
    twins is one (obs_dim, 2H) matrix: `obs_features(s)` is 85% of a critic's FLOPs and is shared
    by every Q(s, .) at the same s (the data action and the policy's action in the advantage).
    An optional `grid` trunk (shared by the twins) first maps s to `obs_dim` features.
    """

    def __init__(self, obs_dim: int, action_dim: int, hidden: list[int], q_max: float | None,
                 grid: GridTrunk | None = None):
        super().__init__()
        self.grid = grid
        h0 = hidden[0]
        fan_in = obs_dim + action_dim
        self.w_obs = nn.Parameter(torch.empty(obs_dim, 2 * h0))
        self.w_act = nn.Parameter(torch.empty(action_dim, 2 * h0))
        self.b_in = nn.Parameter(torch.empty(2 * h0))
        for p in (self.w_obs, self.w_act, self.b_in):
            _uniform_(p, fan_in)
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for h_in, h_out in zip(hidden, hidden[1:] + [1]):
            w, b = torch.empty(2, h_in, h_out), torch.empty(2, 1, h_out)
            _uniform_(w, h_in)
            _uniform_(b, h_in)
            self.weights.append(nn.Parameter(w))
            self.biases.append(nn.Parameter(b))
        self.h0 = h0
        self.q_max = q_max

    def obs_features(self, s: Tensor) -> Tensor:
        """s (B, 2D) -> s @ W_s + b (B, 2H): the action-independent part of layer 1."""
        return torch.addmm(self.b_in, s if self.grid is None else self.grid(s), self.w_obs)

    def from_features(self, s_features: Tensor, a: Tensor, clamp: bool = True) -> Tensor:
        """(B, 2H) features and actions (B, A) -> Q values (2, B), clamped to <= q_max unless `clamp` is False.

        The critic loss takes the unclamped values: a clamped output has no gradient, so a critic whose
        outputs all start above q_max (at initialisation they are small and often all positive) would never
        learn. The clamp bounds the values the update uses: the Bellman target and the advantages."""
        B = s_features.shape[0]
        h = torch.relu(torch.addmm(s_features, a, self.w_act))  # (B, 2H)
        h = h.view(B, 2, self.h0).transpose(0, 1)  # (2, B, H): twin-major
        n = len(self.weights)
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            if i < n - 1:
                h = torch.relu(torch.baddbmm(b, h, w))  # (2, B, H_i+1)
            else:
                with float32_region(h.device):  # Note: 1-wide output in float32: Q differences feed exp()
                    h = torch.baddbmm(b, h.float(), w)  # (2, B, 1)
        q = h.squeeze(-1)  # (2, B)
        return self.bound(q) if clamp else q

    def bound(self, q: Tensor) -> Tensor:
        """Q values clamped to <= q_max (unchanged without one)."""
        return q if self.q_max is None else q.clamp(max=self.q_max)

    def forward(self, s: Tensor, a: Tensor) -> Tensor:
        """Q_1(s, a), Q_2(s, a) stacked: (2, B)."""
        return self.from_features(self.obs_features(s), a)


# ============================================================================ the policy


class AWACPolicy(AtomicSaveMixin, PreTrainedPolicy):
    """Goal-conditioned AWAC on latents: `forward(batch) -> (loss, stats)`, `select_action(batch)`.

    Training batches hold OBS_LATENT, NEXT_OBS_LATENT, GOAL_LATENT (B, D), ACTION (B, A),
    REWARD and DONE (B,) (see val_lerobot.rl.TransitionSampler). `select_action` takes the current
    frame as a latent (OBS_LATENT) or an image (config.image_key) and the goal as GOAL_LATENT or
    GOAL_IMAGE; images are encoded by the VQ-VAE at `config.vqvae_path` (a CCRIG policy: the CVAE at
    `config.ccvae_path`). A saved policy holds a copy of that encoder and its processor files, so the
    folder (or its Hub repo) acts on its own.
    After each optimiser step call `update()` (LeRobot's trainer does) to move the target critics.
    """

    config_class = AWACConfig
    name = "val_awac"

    def __init__(self, config: AWACConfig, dataset_stats=None, dataset_meta=None, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config: AWACConfig = config
        c = config
        width = c.trunk_width  # each network gets its own trunk (make_trunk)
        self.pi = GaussianPolicy(width, c.action_dim, list(c.policy_hidden), c.log_std_min,
                                 c.log_std_max, c.log_std_init, grid=make_trunk(c))
        self.q = TwinQ(width, c.action_dim, list(c.q_hidden), c.q_max, grid=make_trunk(c))
        self.q_target = TwinQ(width, c.action_dim, list(c.q_hidden), c.q_max, grid=make_trunk(c))
        self.q_target.load_state_dict(self.q.state_dict())
        self.q_target.requires_grad_(False)
        # The policy that acts, when averaging: a copy of pi moved towards it after every update.
        self.pi_avg: GaussianPolicy | None = None
        if c.policy_avg_tau > 0:
            self.pi_avg = copy.deepcopy(self.pi).requires_grad_(False)
        self.set_encoder(None)  # the VQ-VAE, loaded on first use
        self.reset()

    # ------------------------------------------------------------------ LeRobot API
    def get_optim_params(self) -> list[dict]:
        c = self.config
        return [
            {"params": list(self.pi.parameters()), "lr": c.policy_lr, "weight_decay": c.policy_weight_decay},
            {"params": list(self.q.parameters()), "lr": c.q_lr, "weight_decay": c.q_weight_decay},
        ]

    def reset(self) -> None:
        """A new episode: a CCRIG policy takes its next frame as the episode's first (the CVAE's context)."""
        object.__setattr__(self, "_context", None)

    # ------------------------------------------------------------------ checkpoints
    def _write_extra(self, tmp_dir) -> None:
        """Save a copy of the image encoder (if the policy has one) under ENCODER_SUBDIRS[its type]."""
        if self._encoder is None and not (self.config.vqvae_path or self.config.ccvae_path):
            return
        encoder = self.encoder()
        if getattr(encoder, "name", None) in ENCODER_SUBDIRS:  # not a stand-in set by set_encoder (tests)
            encoder.save_pretrained(tmp_dir / ENCODER_SUBDIRS[encoder.name])

    @classmethod
    def from_pretrained(cls, pretrained_name_or_path, *, config=None, **kwargs):
        """Load a saved folder or Hub repo (fetched whole); the encoder copy inside it replaces the path the
        policy was trained with."""
        path = model_folder(pretrained_name_or_path, **kwargs)
        if config is None:
            config = read_config(path)
        if (path / ENCODER_SUBDIRS["val_vqvae"]).is_dir():
            config.vqvae_path, config.ccvae_path = str(path / ENCODER_SUBDIRS["val_vqvae"]), None
        elif (path / ENCODER_SUBDIRS["val_ccvae"]).is_dir():
            config.vqvae_path, config.ccvae_path = None, str(path / ENCODER_SUBDIRS["val_ccvae"])
        return super().from_pretrained(path, config=config, **kwargs)

    def autocast(self):
        """bfloat16 autocast when config.bf16 and bf16 is native here (policies/common/precision.py)."""
        return bf16_autocast(self.config.bf16, self.pi.log_std.device)

    def forward(self, batch: dict[str, Tensor]) -> tuple[Tensor, dict]:
        loss, stats = self.loss_terms(batch)
        return loss, {k: float(v) for k, v in stats.items()}

    def loss_terms(self, batch: Mapping[str, Tensor]) -> tuple[Tensor, dict[str, Tensor]]:
        """The AWAC update's loss L_Q + L_pi, and detached statistics (tensors, for cheap logging)."""
        c = self.config
        z, z_next, z_g, a, r, d = self._transition(batch)
        if not c.critic:
            return self._cloning_loss(batch, z, z_g, a)
        s = self.state(z, z_g)  # (B, 2D)
        s_next = self.state(z_next, z_g)  # (B, 2D)
        # --- Bellman target, no gradient ----------------------------------------------------------
        # Note: its own autocast region. Autocast caches the bf16 copy of each weight for the region;
        # a copy first made under no_grad has no autograd history, and the policy would get no gradient.
        with torch.no_grad(), self.autocast():
            mu_next, log_std_next = self.pi(s_next)
            a_next = mu_next if c.target_action == "mean" else sample_gaussian(mu_next, log_std_next)
            q1_next_target, q2_next_target = self.q_target(s_next, a_next)
            min_q_next_target = torch.min(q1_next_target, q2_next_target)
            y = bellman_target(r, d, min_q_next_target, c.discount)  # (B,)
        with self.autocast():
            # --- critic: both twins regress on y --------------------------------------------------
            s_features = self.q.obs_features(s)  # (B, 2H), shared with V(s) below
            q_raw = self.q.from_features(s_features, a, clamp=False)  # (2, B)
            loss_q = critic_loss(q_raw, y)
            q = self.q.bound(q_raw.detach())
            # --- actor: weighted log-likelihood of the data actions -----------------------------
            mu, log_std = self.pi(self.policy_state(z, z_g, s))
            with torch.no_grad():
                a_pi = mu if c.value_action == "mean" else sample_gaussian(mu, log_std)
                v = self.q.from_features(s_features, a_pi).min(dim=0).values  # V(s) = min_i Q_i(s, mu(s))
                advantage = q.min(dim=0).values - v  # A = min_i Q_i(s, a) - V(s)
                w = advantage_weights(advantage, c.beta, c.advantage_clip)
            log_pi = gaussian_log_prob(batch.get(POLICY_TARGET_ACTION, a), mu, log_std)
            loss_pi = policy_loss(log_pi, w)
        stats = {
            "loss_q": loss_q.detach(), "loss_pi": loss_pi.detach(), "q_mean": q_raw.detach().mean(),
            "target_mean": y.mean(), "advantage_mean": advantage.mean(), "weight_max": w.max(),
            "log_pi_mean": log_pi.detach().mean(), "log_std_mean": log_std.detach().mean(),
        }
        return loss_q + loss_pi, stats

    def _cloning_loss(self, batch: Mapping[str, Tensor], z: Tensor, z_g: Tensor, a: Tensor) -> tuple[Tensor, dict]:
        """config.critic=False: L_pi with every weight 1, -E[log pi(a | s)]; no critic is evaluated."""
        with self.autocast():
            mu, log_std = self.pi(self.policy_state(z, z_g))
            log_pi = gaussian_log_prob(batch.get(POLICY_TARGET_ACTION, a), mu, log_std)
            loss_pi = -log_pi.mean()
        return loss_pi, {"loss_pi": loss_pi.detach(), "log_pi_mean": log_pi.detach().mean(),
                         "log_std_mean": log_std.detach().mean()}

    def state(self, z: Tensor, z_g: Tensor) -> Tensor:
        """s = [z, z_g] (B, 2D), written once in the compute dtype (bf16 under config.bf16), so that
        autocast does not cast the widest tensors of the update again at every layer that reads them."""
        B, D = z.shape
        dtype = torch.bfloat16 if use_bf16(self.config.bf16, z.device) else torch.float32
        s = torch.empty(B, 2 * D, dtype=dtype, device=z.device)
        s[:, :D].copy_(z)
        s[:, D:].copy_(z_g)
        return s

    def policy_state(self, z: Tensor, z_g: Tensor, s: Tensor | None = None) -> Tensor:
        """What the policy's loss reads: noisy_state(z, z_g) under config.input_noise, else s = state(z, z_g)
        (passed in when the caller has built it already)."""
        if self.config.input_noise > 0:
            return self.noisy_state(z, z_g)
        return self.state(z, z_g) if s is None else s

    def noisy_state(self, z: Tensor, z_g: Tensor) -> Tensor:
        """state(z, z_g) with N(0, config.input_noise^2) added to every latent dimension of both."""
        sigma = self.config.input_noise
        return self.state(z + sigma * torch.randn_like(z), z_g + sigma * torch.randn_like(z_g))

    @torch.no_grad()
    def update(self) -> None:
        """Polyak step of the target critics, Qbar <- Qbar + tau (Q - Qbar), and of the policy average
        (config.policy_avg_tau) when there is one."""
        if self.config.critic:
            torch._foreach_lerp_(list(self.q_target.parameters()), list(self.q.parameters()), self.config.tau)
        if self.pi_avg is not None:
            torch._foreach_lerp_(list(self.pi_avg.parameters()), list(self.pi.parameters()), self.config.policy_avg_tau)

    def acting_policy(self) -> GaussianPolicy:
        """The network `select_action` uses: the weight average if config.policy_avg_tau > 0, else pi."""
        return self.pi if self.pi_avg is None else self.pi_avg

    def action_distribution(self, z: Tensor, z_g: Tensor, net: GaussianPolicy | None = None) -> tuple[Tensor, Tensor]:
        """(mu, log_std), each (B, A) in float32, of `net` (default pi) at latents z, z_g (B, D). The way to
        call a policy network from outside its update: state() is in the compute dtype, which the
        network reads only under this policy's autocast."""
        with self.autocast():
            mu, log_std = (self.pi if net is None else net)(self.state(z, z_g))
        return mu.float(), log_std.float()

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], deterministic: bool | None = None, **kwargs) -> Tensor:
        """(B, A) actions in [action_low, action_high] for the current frame and goal in `batch`.

        deterministic=None returns the mean in eval mode (`policy.eval()`) and a sample of pi in
        train mode (online exploration: the stochastic policy is the only exploration noise), its
        standard deviation scaled by `config.exploration_scale`.
        """
        c = self.config
        if c.ccvae_path and OBS_LATENT not in batch and c.image_key in batch and self._context is None:
            self._context = self._images(batch, c.image_key)  # the episode's first frame
        z = self._latent(batch, OBS_LATENT, c.image_key)
        z_g = self._latent(batch, GOAL_LATENT, GOAL_IMAGE)
        if z.shape[0] != z_g.shape[0]:
            raise UserError(f"the batch holds {z.shape[0]} current frame(s) but {z_g.shape[0]} goal(s)")
        mu, log_std = self.action_distribution(z, z_g, self.acting_policy())
        if deterministic is None:
            deterministic = not self.training
        if deterministic or c.exploration_scale == 0:
            a = mu
        else:  # sample_gaussian's draw with sigma scaled (at scale 1 bit for bit sample_gaussian's)
            a = mu + torch.randn_like(mu) * log_std.exp() * c.exploration_scale
        return a.clamp(c.action_low, c.action_high)

    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        return self.select_action(batch, **kwargs)[:, None, :]  # (B, 1, A)

    # ------------------------------------------------------------------ inputs
    def _transition(self, batch: Mapping[str, Tensor]) -> tuple[Tensor, ...]:
        D, A = self.config.latent_dim, self.config.action_dim
        for key, width in ((OBS_LATENT, D), (NEXT_OBS_LATENT, D), (GOAL_LATENT, D), (ACTION, A)):
            if key not in batch:
                raise UserError(f"AWAC training batch has no key '{key}' (keys: {sorted(batch)}); "
                                f"expected a (B, {width}) tensor (see val_lerobot.rl.TransitionSampler)")
            x = batch[key]
            if x.ndim != 2 or x.shape[1] != width:
                raise UserError(f"AWAC training batch key '{key}' has shape {tuple(x.shape)}; expected (B, {width})")
        for key in (REWARD, DONE):
            if key not in batch:
                raise UserError(f"AWAC training batch has no key '{key}'; expected a (B,) tensor")
        r = batch[REWARD].reshape(-1).float()
        d = batch[DONE].reshape(-1).float()
        return batch[OBS_LATENT], batch[NEXT_OBS_LATENT], batch[GOAL_LATENT], batch[ACTION], r, d

    def set_encoder(self, encoder) -> None:
        """Use `encoder` (anything with `encode(images) -> (B, latent_dim)`) for image inputs.

        Stored outside the module tree: the encoder is not part of this policy's state dict.
        """
        object.__setattr__(self, "_encoder", encoder)

    def encoder(self):
        """The VQ-VAE (or a CCRIG policy's CVAE) that turns images into latents, loaded from
        config.vqvae_path (config.ccvae_path) on first use."""
        if self._encoder is None:
            c = self.config
            if not (c.vqvae_path or c.ccvae_path):
                raise UserError(
                    "val_awac was given an image but has no encoder: set policy.vqvae_path to a val_vqvae "
                    f"checkpoint, or pass latents under '{OBS_LATENT}' and '{GOAL_LATENT}'"
                )
            if c.vqvae_path:
                from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy as cls

                path, width = c.vqvae_path, lambda m: m.config.latent_dim
            else:
                from val_lerobot.policies.ccvae.modeling_ccvae import CCVAEPolicy as cls

                path, width = c.ccvae_path, lambda m: m.config.goal_dim
            try:
                # Loaded on first use, which may be mid-training (the first checkpoint saves a copy): building
                # the module must not draw from the global RNG, or a resumed run would draw other numbers.
                with torch.random.fork_rng(devices=[]):
                    model = cls.from_pretrained(path)
            except Exception as e:
                raise UserError(f"val_awac: cannot load its encoder from {path!r} ({type(e).__name__}: {e}); "
                                "a policy saved by this version holds a copy in its own folder") from e
            model.to(self.pi.log_std.device).eval()
            if width(model) != c.latent_dim:
                raise UserError(
                    f"the {model.name} model at {path} gives {width(model)}-d latents; this "
                    f"policy expects policy.latent_dim={c.latent_dim}"
                )
            self.set_encoder(model)
        return self._encoder

    @staticmethod
    def _images(batch: Mapping[str, Tensor], key: str) -> Tensor:
        images = torch.as_tensor(batch[key])
        return images[None] if images.ndim == 3 else images

    def _latent(self, batch: Mapping[str, Tensor], latent_key: str, image_key: str) -> Tensor:
        """(B, D) float32 latent from `batch[latent_key]`, else the encoded `batch[image_key]`."""
        D = self.config.latent_dim
        if latent_key in batch:
            z = torch.as_tensor(batch[latent_key]).float()
            z = z[None] if z.ndim == 1 else z
            if z.ndim != 2 or z.shape[1] != D:
                raise UserError(f"batch key '{latent_key}' has shape {tuple(batch[latent_key].shape)}; "
                                f"expected ({D},) or (B, {D})")
            check_finite(latent_key, z)
        elif image_key in batch:
            images = self._images(batch, image_key)
            encoder = self.encoder()
            if getattr(encoder, "name", None) == "val_ccvae":
                context = self._context if self._context is not None else images
                if context.shape[0] != images.shape[0]:
                    raise UserError(f"the episode began with {context.shape[0]} frame(s) but the batch holds "
                                    f"{images.shape[0]}: call reset() between episodes")
                z = encoder.encode(images, context).float()
            else:
                z = encoder.encode(images).float()
        else:
            raise UserError(f"batch needs '{latent_key}' (a latent) or '{image_key}' (an image); "
                            f"it has keys {sorted(batch)}")
        return z.to(self.pi.log_std.device)
