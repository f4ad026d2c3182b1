"""Configuration of goal-conditioned AWAC on VQ-VAE latents (`--policy.type=val_awac`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from lerobot.configs.policies import PreTrainedConfig
from lerobot.configs.types import FeatureType, NormalizationMode, PolicyFeature
from lerobot.optim.optimizers import AdamConfig

from val_lerobot.constants import ACTION, GOAL_LATENT, OBS_IMAGE, OBS_LATENT
from val_lerobot.policies.common.config import NoActionRewardDeltasMixin, identity_normalization


@PreTrainedConfig.register_subclass("val_awac")
@dataclass
class AWACConfig(NoActionRewardDeltasMixin, PreTrainedConfig):
    r"""Advantage-weighted actor-critic over latents, conditioned on a latent goal.

    State s = (z, z_g): the VQ-VAE latent of the current frame and of the goal, concatenated.
    Twin critics Q_1, Q_2 with Polyak-averaged targets \bar Q_i; a Gaussian policy \pi.

    Critic (for i = 1, 2; a' sampled from the current policy; no entropy term):

    .. math::
        y = r + \gamma (1 - d) \min_{j} \bar Q_j(s', a'),\quad a' \sim \pi(\cdot | s')

        L_Q = \sum_i \mathbb{E}_{(s,a,r,s',d) \sim \mathcal{R}} [(Q_i(s, a) - y)^2]

    Actor, with the advantage of the data action over the policy's mean action:

    .. math::
        A(s, a) = \min_i Q_i(s, a) - \min_i Q_i(s, \mu_\pi(s))

        w = B \cdot \operatorname{softmax}_{\text{batch}}\big(\min(A, c) / \beta\big)

        L_\pi = -\mathbb{E}_{(s, a) \sim \mathcal{R}} [\, w \log \pi(a | s) \,]

    with c = `advantage_clip` (an upper clip of A, applied before the division by beta) and B the
    batch size, so the weights average to 1. The Q values in the target and the advantages are clamped
    to <= `q_max` (rewards are in {-1, 0}); the critic loss takes the critics' unclamped output. Targets
    are computed under `torch.no_grad()`.

    References: A. Nair, M. Dalal, A. Gupta, S. Levine, "Accelerating Online Reinforcement Learning
    with Offline Datasets" (AWAC), arXiv:2006.09359, 2020; A. Khazatsky, A. Nair, D. Jing,
    S. Levine, "What Can I Do Here? Learning New Skills by Imagining Visual Affordances" (VAL),
    ICRA 2021, Sec. IV-C and Table IV. Defaults are the VAL paper's.
    """

    # --- sizes -------------------------------------------------------------------------------
    latent_dim: int = 720
    """Floats in z (and in z_g): the VQ-VAE's 12x12 grid of 5-d codes."""
    action_dim: int = 4
    """Action (dx, dy, dz, gripper), each in [-1, 1]."""
    policy_hidden: list[int] = field(default_factory=lambda: [256, 256, 256, 256])
    """Hidden widths of the policy MLP (paper: [256] x 4)."""
    q_hidden: list[int] = field(default_factory=lambda: [256, 256])
    """Hidden widths of each critic MLP (paper: [256, 256])."""
    trunk: str = "mlp"
    """What reads (z, z_g) first: "mlp" (the paper: the MLPs take the flat 2 x latent_dim vector) or
    "conv" (z and z_g as code grids stacked on the channel axis, then `conv_channels` 3x3 convolutions
    and a linear layer to `conv_features`, in front of each MLP: the policy and the critics each have
    their own). "conv" needs a grid latent (the VQ-VAE's), latent_dim = grid_channels x G x G."""
    grid_channels: int = 5
    """With trunk="conv": channels of one latent's code grid (the VQ-VAE's embedding size, 5)."""
    conv_channels: list[int] = field(default_factory=lambda: [16, 32])
    """With trunk="conv": output channels of the 3x3 convolutions; the second has stride 2."""
    conv_features: int = 256
    """With trunk="conv": width of the linear layer after the convolutions (the MLPs' input)."""

    # --- policy distribution -------------------------------------------------------------------
    log_std_min: float = -6.0
    """Lower clamp of the state-independent log standard deviation (paper: -6)."""
    log_std_max: float = 0.0
    """Upper clamp of the log standard deviation (paper: 0)."""
    log_std_init: float = 0.0
    """Initial value of the (learned, state-independent) log standard deviation."""
    exploration_scale: float = 1.0
    """Sampled (non-deterministic) actions are mu + exploration_scale x sigma x noise: 1 samples pi (the paper's online
    exploration), smaller explores closer to the mean action, 0 acts with the mean. Training losses
    always use pi itself."""
    action_low: float = -1.0
    """Actions given to the env are clipped to [action_low, action_high]."""
    action_high: float = 1.0
    """See action_low."""

    # --- critic ----------------------------------------------------------------------------------
    discount: float = 0.99
    """gamma of the Bellman target."""
    tau: float = 5e-3
    """Polyak rate of the target critics: target <- (1 - tau) target + tau online, once per update."""
    q_max: float | None = 0.0
    """Q values the update uses (the target critics' in the Bellman target, the critics' in the advantages)
    are clamped to <= q_max; rewards are in {-1, 0}, so 0. The critics regress with their unclamped output,
    so that one starting above q_max still gets a gradient. None disables the clamp."""
    target_action: str = "sample"
    """a' in the target: "sample" (a' ~ pi(s'), the authors' code) or "mean" (mu_pi(s'))."""

    critic: bool = True
    """Train the twin critics and weight the policy's loss by their advantages (AWAC). False:
    goal-conditioned behaviour cloning, the beta -> inf limit of AWAC: every weight is 1, and the
    critics are kept in the checkpoint but never updated nor evaluated (about 3.6x fewer FLOPs per
    update at the paper's sizes; docs/rl.md, "Behaviour cloning without critics")."""

    # --- actor ----------------------------------------------------------------------------------
    beta: float = 0.3
    """Temperature of the advantage weights softmax(A / beta) (paper: 0.3)."""
    advantage_clip: float | None = 2.0
    """Upper clip applied to the advantage A itself (in Q units, before dividing by beta): A <- min(A, 2).
    No lower clip. None disables."""
    value_action: str = "mean"
    """Action at which the baseline V(s) = min_i Q_i(s, .) is taken: "mean" (mu_pi(s), the paper) or
    "sample" (a ~ pi(s))."""

    # --- optimisation -----------------------------------------------------------------------------
    policy_lr: float = 3e-4
    """Adam learning rate of the policy."""
    q_lr: float = 3e-4
    """Adam learning rate of the critics."""
    policy_weight_decay: float = 1e-4
    """L2 weight decay of the policy (Adam's coupled `weight_decay`, as the authors' code)."""
    q_weight_decay: float = 0.0
    """L2 weight decay of the critics."""
    input_noise: float = 0.0
    """> 0: in training losses the policy reads z + n and z_g + n', n, n' ~ N(0, input_noise^2) per
    latent dimension, drawn afresh for every row of every batch (the critics and acting read the clean
    latents): a smoothness regulariser of pi over the latent; 0: off (the paper's)."""
    policy_avg_tau: float = 0.0
    """> 0: keep an average of the policy's weights, pi_avg <- pi_avg + rate (pi - pi_avg) once per
    update, and act with it in `select_action` (1e-3 averages over ~1,000 updates); 0: act with the
    trained weights (the paper's). Training losses always use the trained policy."""
    batch_size: int = 1024
    """Transitions per update (paper: 1024)."""
    goal_epsilon: float | None = None
    """The reward's eps the policy was trained with: the latent distance within which a goal counts as
    reached (written by the recipe). A goal-reaching agent told to stop at its goal stops there. None:
    not recorded (checkpoints from before 2026-12-18)."""
    bf16: bool = True
    """Run the hidden layers under bfloat16 autocast where bf16 is native (2-4x faster there; fp32 on a
    CPU without it, policies/common/precision.py). Output heads, the
    Bellman target, the advantages, weights and log-probabilities stay in float32."""

    # --- image inputs -------------------------------------------------------------------------------
    image_key: str = OBS_IMAGE
    """Batch key of the current camera frame, used by `select_action` when no latent is given."""
    vqvae_path: str | None = None
    """Directory (or Hub id) of a `val_vqvae` checkpoint. Needed only when `select_action` is given
    images (current frame or goal) instead of latents. A saved policy holds a copy of it in its
    `vqvae/` sub-folder, and loading points this at that copy (so a copied or pulled model acts alone)."""
    ccvae_path: str | None = None
    """A CCRIG policy: directory (or Hub id) of the `val_ccvae` checkpoint whose latents it acts on (in place
    of vqvae_path; saved inside the policy under `ccvae/` alike). Its images are encoded given the
    episode's first frame, which `select_action` keeps from its first call after `reset()`."""

    normalization_mapping: dict[str, NormalizationMode] = field(default_factory=identity_normalization)
    """No normalization: latents are used as the VQ-VAE gives them, actions are already in [-1, 1]."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.latent_dim < 1 or self.action_dim < 1:
            raise ValueError(f"latent_dim and action_dim must be >= 1, got {self.latent_dim}, {self.action_dim}")
        if not self.policy_hidden or not self.q_hidden or min(self.policy_hidden + self.q_hidden) < 1:
            raise ValueError(f"policy_hidden and q_hidden must be non-empty lists of widths >= 1, got "
                             f"{self.policy_hidden}, {self.q_hidden}")
        if not self.log_std_min <= self.log_std_init <= self.log_std_max:
            raise ValueError(f"need log_std_min <= log_std_init <= log_std_max, got "
                             f"{self.log_std_min}, {self.log_std_init}, {self.log_std_max}")
        if not self.exploration_scale >= 0:
            raise ValueError(f"exploration_scale must be >= 0 (1: sample pi; 0: the mean action), got "
                             f"{self.exploration_scale}")
        if not 0.0 <= self.discount <= 1.0:
            raise ValueError(f"discount must be in [0, 1], got {self.discount}")
        if not 0.0 < self.tau <= 1.0:
            raise ValueError(f"tau must be in (0, 1], got {self.tau}")
        if self.beta <= 0:
            raise ValueError(f"beta must be > 0, got {self.beta}")
        if not 0.0 <= self.policy_avg_tau <= 1.0:
            raise ValueError(f"policy_avg_tau must be in [0, 1] (0: no weight average), got {self.policy_avg_tau}")
        if self.target_action not in ("sample", "mean"):
            raise ValueError(f"target_action must be 'sample' or 'mean', got {self.target_action!r}")
        if self.value_action not in ("sample", "mean"):
            raise ValueError(f"value_action must be 'sample' or 'mean', got {self.value_action!r}")
        if self.batch_size < 1:
            raise ValueError(f"batch_size must be >= 1, got {self.batch_size}")
        if self.vqvae_path and self.ccvae_path:
            raise ValueError("give vqvae_path (a VAL policy) or ccvae_path (a CCRIG policy), not both")
        if self.trunk not in ("mlp", "conv"):
            raise ValueError(f"trunk must be 'mlp' or 'conv', got {self.trunk!r}")
        if self.trunk == "conv":
            side = math.isqrt(self.latent_dim // max(self.grid_channels, 1))
            if self.grid_channels < 1 or self.grid_channels * side * side != self.latent_dim:
                raise ValueError(f"trunk='conv' needs latent_dim = grid_channels x G x G (a code grid); got "
                                 f"latent_dim={self.latent_dim}, grid_channels={self.grid_channels}")
            if not self.conv_channels or min(self.conv_channels) < 1 or self.conv_features < 1:
                raise ValueError(f"conv_channels must be non-empty widths >= 1 and conv_features >= 1, got "
                                 f"{self.conv_channels}, {self.conv_features}")

    @property
    def obs_dim(self) -> int:
        """Input width of the networks: z and z_g concatenated."""
        return 2 * self.latent_dim

    @property
    def trunk_width(self) -> int:
        """Input width of the MLPs: obs_dim after the "mlp" trunk (none), conv_features after "conv"."""
        return self.conv_features if self.trunk == "conv" else self.obs_dim

    @property
    def grid_side(self) -> int:
        """G of the G x G code grid (trunk="conv")."""
        return math.isqrt(self.latent_dim // self.grid_channels)

    def get_optimizer_preset(self) -> AdamConfig:
        # Per-group lr and weight decay come from `AWACPolicy.get_optim_params`; no clipping (paper).
        return AdamConfig(lr=self.policy_lr, weight_decay=0.0, grad_clip_norm=0.0)

    def get_scheduler_preset(self) -> None:
        return None

    def validate_features(self) -> None:
        if not self.input_features:
            self.input_features = {
                OBS_LATENT: PolicyFeature(type=FeatureType.STATE, shape=(self.latent_dim,)),
                GOAL_LATENT: PolicyFeature(type=FeatureType.STATE, shape=(self.latent_dim,)),
            }
        if not self.output_features:
            self.output_features = {ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(self.action_dim,))}
        action = self.output_features.get(ACTION)
        if action is not None and tuple(action.shape) != (self.action_dim,):
            raise ValueError(
                f"output feature '{ACTION}' has shape {tuple(action.shape)}; this config has "
                f"action_dim={self.action_dim}: set policy.action_dim to match the dataset"
            )
        for key in (OBS_LATENT, GOAL_LATENT):
            ft = self.input_features.get(key)
            if ft is not None and tuple(ft.shape) != (self.latent_dim,):
                raise ValueError(
                    f"input feature '{key}' has shape {tuple(ft.shape)}; expected ({self.latent_dim},) "
                    f"(policy.latent_dim)"
                )

    @property
    def observation_delta_indices(self) -> None:
        return None
