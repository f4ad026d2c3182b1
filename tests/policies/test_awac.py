"""val_awac: the AWAC loss on hand-built batches, the fused twin critics, the plugin contract."""

from __future__ import annotations

import math

import pytest
import torch
from lerobot.configs.policies import PreTrainedConfig
from lerobot.policies.factory import get_policy_class, make_policy_config, make_pre_post_processors

from val_lerobot.constants import (
    ACTION,
    DONE,
    GOAL_IMAGE,
    GOAL_LATENT,
    NEXT_OBS_LATENT,
    OBS_IMAGE,
    OBS_LATENT,
    REWARD,
)
from val_lerobot.errors import UserError
from val_lerobot.policies.awac.configuration_awac import AWACConfig
from val_lerobot.policies.awac.modeling_awac import (
    AWACPolicy,
    TwinQ,
    advantage_weights,
    bellman_target,
    critic_loss,
    gaussian_log_prob,
)

D, A, B = 6, 3, 16


def small_config(**kw) -> AWACConfig:
    base = dict(device="cpu", latent_dim=D, action_dim=A, policy_hidden=[16, 16], q_hidden=[16, 16], bf16=False)
    return AWACConfig(**(base | kw))


def batch(seed: int = 0, b: int = B) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    return {
        OBS_LATENT: torch.randn(b, D, generator=g), NEXT_OBS_LATENT: torch.randn(b, D, generator=g),
        GOAL_LATENT: torch.randn(b, D, generator=g), ACTION: torch.rand(b, A, generator=g) * 2 - 1,
        REWARD: -(torch.rand(b, generator=g) > 0.3).float(), DONE: (torch.rand(b, generator=g) > 0.8).float(),
    }


# ------------------------------------------------------------------ the pieces of the loss, by hand


def test_advantage_weights_softmax_times_batch_with_upper_clip():
    adv = torch.tensor([0.0, 1.0, 3.0, -1.0, 2.0])
    w = advantage_weights(adv, beta=0.3, clip=2.0)
    clipped = [0.0, 1.0, 2.0, -1.0, 2.0]  # A clipped from above at 2, in Q units, before / beta
    expo = [math.exp(a / 0.3) for a in clipped]
    expected = torch.tensor([5 * e / sum(expo) for e in expo])
    torch.testing.assert_close(w, expected)
    assert w.mean().item() == pytest.approx(1.0)
    assert w[2] == w[4]  # A = 3 weighs as A = 2: the clip binds
    assert w[3] > 0  # no lower clip: negative advantages keep a (small) weight
    unclipped = advantage_weights(adv, beta=0.3, clip=None)
    assert unclipped[2] > unclipped[4]


def test_bellman_target_and_critic_loss_by_hand():
    r = torch.tensor([-1.0, 0.0, -1.0])
    d = torch.tensor([0.0, 0.0, 1.0])
    q_next = torch.tensor([-10.0, -2.0, -7.0])
    y = bellman_target(r, d, q_next, 0.99)
    torch.testing.assert_close(y, torch.tensor([-1 - 9.9, -1.98, -1.0]))  # done: no bootstrap
    q = torch.stack([y + 1.0, y - 2.0])  # twin 1 off by 1, twin 2 off by 2
    assert critic_loss(q, y).item() == pytest.approx(1.0 + 4.0)  # sum over twins of each MSE


def test_gaussian_log_prob_matches_torch_distributions():
    mu, log_std, a = torch.randn(4, A), torch.randn(A) * 0.5, torch.randn(4, A)
    ref = torch.distributions.Normal(mu, log_std.exp()).log_prob(a).sum(-1)
    torch.testing.assert_close(gaussian_log_prob(a, mu, log_std), ref)


def test_fused_twin_q_equals_two_separate_mlps_and_clamps():
    torch.manual_seed(0)
    q = TwinQ(obs_dim=2 * D, action_dim=A, hidden=[8, 5], q_max=None)
    s, a = torch.randn(7, 2 * D), torch.randn(7, A)
    out = q(s, a)
    for i in range(2):
        cols = slice(8 * i, 8 * (i + 1))
        h = torch.relu(s @ q.w_obs[:, cols] + a @ q.w_act[:, cols] + q.b_in[cols])
        h = torch.relu(h @ q.weights[0][i] + q.biases[0][i])
        ref = (h @ q.weights[1][i] + q.biases[1][i]).squeeze(-1)
        torch.testing.assert_close(out[i], ref)
    assert not torch.allclose(out[0], out[1])  # the twins are independent networks
    with torch.no_grad():
        q.biases[-1][0].fill_(100.0)  # twin 1 now predicts large positive values
    q.q_max = 0.0
    clamped = q(s, a)
    assert (clamped <= 0).all() and (clamped[0] == 0).all()


def test_a_critic_whose_outputs_all_start_above_q_max_still_learns():
    """The clamp to q_max bounds the target and the advantages, not the regression: an untrained critic's
    outputs are small and can all be positive, and a clamped output has no gradient (such critics stayed at
    exactly 0 for a whole practice phase before)."""
    torch.manual_seed(0)
    policy = AWACPolicy(small_config(q_max=0.0))
    with torch.no_grad():
        for q in (policy.q, policy.q_target):
            q.biases[-1].fill_(0.5)  # every output of both twins now starts above q_max = 0
    b = batch(0) | {REWARD: -torch.ones(B), DONE: torch.ones(B)}  # y = -1 everywhere
    s = torch.cat([b[OBS_LATENT], b[GOAL_LATENT]], -1)
    assert (policy.q(s, b[ACTION]) == 0).all() and (policy.q.from_features(policy.q.obs_features(s), b[ACTION], clamp=False) > 0).all()
    loss, stats = policy.loss_terms(b)
    assert stats["q_mean"] > 0  # the statistic reports what the critics predict, unclamped
    loss.backward()
    assert policy.q.biases[-1].grad.abs().sum() > 0  # the regression reaches the critics
    opt = torch.optim.Adam(policy.q.parameters(), lr=1e-2)
    for _ in range(200):
        opt.zero_grad()
        policy.loss_terms(b)[0].backward()
        opt.step()
    raw = policy.q.from_features(policy.q.obs_features(s), b[ACTION], clamp=False)
    assert (raw - (-1.0)).abs().max() < 0.2  # learned y = -1 from above q_max


def reference_losses(policy: AWACPolicy, b: dict) -> tuple[torch.Tensor, torch.Tensor]:
    """AWAC written out plainly from the networks (target_action = value_action = mean)."""
    c = policy.config
    s = torch.cat([b[OBS_LATENT], b[GOAL_LATENT]], -1)
    s_next = torch.cat([b[NEXT_OBS_LATENT], b[GOAL_LATENT]], -1)
    with torch.no_grad():
        mu_next, _ = policy.pi(s_next)
        q_next = policy.q_target(s_next, mu_next)
        y = b[REWARD] + c.discount * (1 - b[DONE]) * torch.minimum(q_next[0], q_next[1])
    q = policy.q(s, b[ACTION])
    loss_q = ((q[0] - y) ** 2).mean() + ((q[1] - y) ** 2).mean()
    mu, log_std = policy.pi(s)
    with torch.no_grad():
        v = policy.q(s, mu).min(0).values
        adv = (q.min(0).values - v).clamp(max=c.advantage_clip)
        w = torch.softmax(adv / c.beta, 0) * s.shape[0]
    log_pi = torch.distributions.Normal(mu, log_std.exp()).log_prob(b[ACTION]).sum(-1)
    return loss_q, -(w * log_pi).mean()


def test_loss_equals_plain_awac_and_gradients_stay_in_their_networks():
    torch.manual_seed(0)
    policy = AWACPolicy(small_config(target_action="mean", q_max=None))
    with torch.no_grad():  # make the target twins differ so that min() matters
        for p in policy.q_target.parameters():
            p.add_(0.3 * torch.randn_like(p))
    b = batch()
    loss, stats = policy.loss_terms(b)
    ref_q, ref_pi = reference_losses(policy, b)
    torch.testing.assert_close(stats["loss_q"], ref_q.detach())
    torch.testing.assert_close(stats["loss_pi"], ref_pi.detach())
    # Targets and weights under no_grad: the critic loss sends no gradient to the policy and the
    # policy loss none to the critics, so grad(L_Q + L_pi) splits exactly into the two references.
    loss.backward()
    grads_pi = torch.autograd.grad(ref_pi, list(policy.pi.parameters()))
    grads_q = torch.autograd.grad(ref_q, list(policy.q.parameters()))
    for p, g in zip(policy.pi.parameters(), grads_pi):
        torch.testing.assert_close(p.grad, g)
    for p, g in zip(policy.q.parameters(), grads_q):
        torch.testing.assert_close(p.grad, g)
    assert all(p.grad is None for p in policy.q_target.parameters())


def test_target_uses_min_of_twins():
    torch.manual_seed(0)
    policy = AWACPolicy(small_config(target_action="mean", q_max=None))
    with torch.no_grad():
        policy.q_target.biases[-1][0].fill_(-50.0)  # twin 1 far below twin 2 everywhere
    b = batch()
    _, stats = policy.loss_terms(b)
    s_next = torch.cat([b[NEXT_OBS_LATENT], b[GOAL_LATENT]], -1)
    with torch.no_grad():
        q_next = policy.q_target(s_next, policy.pi(s_next)[0])
    assert (q_next[0] < q_next[1]).all()
    expected = (b[REWARD] + 0.99 * (1 - b[DONE]) * q_next[0]).mean()
    torch.testing.assert_close(stats["target_mean"], expected)


# ------------------------------------------------------------------ the plugin contract


def test_plugin_is_found_by_lerobot_factory_and_has_paper_defaults():
    cfg = make_policy_config("val_awac", device="cpu")
    assert isinstance(cfg, AWACConfig) and get_policy_class("val_awac") is AWACPolicy
    assert (cfg.policy_hidden, cfg.q_hidden, cfg.log_std_min, cfg.log_std_max) == ([256] * 4, [256, 256], -6, 0)
    assert (cfg.discount, cfg.tau, cfg.beta, cfg.advantage_clip, cfg.q_max) == (0.99, 5e-3, 0.3, 2.0, 0.0)
    assert (cfg.policy_lr, cfg.q_lr, cfg.policy_weight_decay, cfg.q_weight_decay) == (3e-4, 3e-4, 1e-4, 0.0)
    assert cfg.batch_size == 1024 and cfg.latent_dim == 720
    pre, post = make_pre_post_processors(cfg)
    out = pre({OBS_LATENT: torch.zeros(720), GOAL_LATENT: torch.ones(720)})  # the goal key survives
    assert torch.equal(out[GOAL_LATENT].reshape(-1), torch.ones(720))
    action = post(AWACPolicy(cfg).select_action(out))
    assert action.shape == (1, 4)


def test_forward_backward_update_changes_parameters_and_moves_targets_by_tau():
    torch.manual_seed(0)
    policy = AWACPolicy(small_config())
    loss, info = policy.forward(batch())
    assert loss.ndim == 0 and torch.isfinite(loss) and all(isinstance(v, float) for v in info.values())
    params = [p for g in policy.get_optim_params() for p in g["params"]]
    assert len(params) == len(list(policy.pi.parameters())) + len(list(policy.q.parameters()))
    opt = step_and_check_every_parameter(policy, batch())
    assert [g["weight_decay"] for g in opt.param_groups] == [1e-4, 0.0]


def step_and_check_every_parameter(policy: AWACPolicy, b: dict):
    """One optimiser step and target update: every tensor of the state dict changes, and each target
    critic tensor moves by exactly tau toward its online one. Returns the optimiser."""
    cfg = policy.config
    before = {k: v.clone() for k, v in policy.state_dict().items()}
    loss, _ = policy.forward(b)
    opt = cfg.get_optimizer_preset().build(policy.get_optim_params())
    loss.backward()
    opt.step()
    policy.update()
    after = policy.state_dict()
    for k in before:
        assert not torch.equal(before[k], after[k]), f"{k} did not change"
        if k.startswith("q_target."):
            online = after["q." + k.removeprefix("q_target.")]
            torch.testing.assert_close(after[k], before[k] + cfg.tau * (online - before[k]))
    return opt


def test_save_load_gives_identical_outputs(tmp_path):
    torch.manual_seed(0)
    policy = AWACPolicy(small_config())
    with torch.no_grad():
        for p in policy.q.parameters():  # online and target critics differ, as after training
            p.add_(0.1)
    policy.save_pretrained(tmp_path / "ckpt")
    assert not list((tmp_path / "ckpt").glob(".tmp-*"))
    loaded = AWACPolicy.from_pretrained(tmp_path / "ckpt")
    assert PreTrainedConfig.from_pretrained(tmp_path / "ckpt").type == "val_awac"
    sd_a, sd_b = policy.state_dict(), loaded.state_dict()
    assert sd_a.keys() == sd_b.keys() and all(torch.equal(sd_a[k], sd_b[k]) for k in sd_a)
    b = batch(3)
    policy.eval()
    assert torch.equal(policy.select_action(b), loaded.select_action(b))
    torch.manual_seed(1)
    out_a = policy.loss_terms(b)[0]
    torch.manual_seed(1)
    out_b = loaded.loss_terms(b)[0]
    assert torch.equal(out_a, out_b)


def test_policy_average_moves_by_its_rate_acts_and_round_trips(tmp_path):
    """policy_avg_tau: pi_avg <- pi_avg + rate (pi - pi_avg) after each update; select_action uses it;
    it is saved with the policy. With the default 0 there is no average and the state dict is as before."""
    assert AWACPolicy(small_config()).pi_avg is None
    assert not any(k.startswith("pi_avg.") for k in AWACPolicy(small_config()).state_dict())
    torch.manual_seed(0)
    rate = 0.25
    policy = AWACPolicy(small_config(policy_avg_tau=rate))
    before = {k: v.clone() for k, v in policy.state_dict().items()}
    step_and_check_every_parameter(policy, batch())
    after = policy.state_dict()
    for k in before:
        if k.startswith("pi_avg."):
            trained = after["pi." + k.removeprefix("pi_avg.")]
            torch.testing.assert_close(after[k], before[k] + rate * (trained - before[k]))
    assert not any(p.requires_grad for p in policy.pi_avg.parameters())
    assert all(p.grad is None for p in policy.pi_avg.parameters())

    b = batch(3)
    policy.eval()
    acted = policy.select_action(b)
    with torch.no_grad():
        mu_avg, _ = policy.pi_avg(policy.state(b[OBS_LATENT], b[GOAL_LATENT]))
        mu_pi, _ = policy.pi(policy.state(b[OBS_LATENT], b[GOAL_LATENT]))
    torch.testing.assert_close(acted, mu_avg.clamp(-1, 1))
    assert not torch.allclose(acted, mu_pi.clamp(-1, 1))  # the trained weights would act otherwise

    policy.save_pretrained(tmp_path / "ckpt")
    loaded = AWACPolicy.from_pretrained(tmp_path / "ckpt")
    assert loaded.config.policy_avg_tau == rate
    sd_a, sd_b = policy.state_dict(), loaded.state_dict()
    assert sd_a.keys() == sd_b.keys() and all(torch.equal(sd_a[k], sd_b[k]) for k in sd_a)
    assert torch.equal(loaded.eval().select_action(b), acted)
    with pytest.raises(ValueError, match="policy_avg_tau"):
        small_config(policy_avg_tau=1.5)


def test_select_action_from_latents_shapes_bounds_and_modes():
    torch.manual_seed(0)
    policy = AWACPolicy(small_config())
    b = batch()
    policy.eval()
    a = policy.select_action(b)
    assert a.shape == (B, A) and (a.abs() <= 1).all()
    assert torch.equal(a, policy.select_action(b))  # eval: the mean, deterministic
    policy.train()
    assert not torch.equal(policy.select_action(b), policy.select_action(b))  # train: samples of pi
    single = policy.select_action({OBS_LATENT: b[OBS_LATENT][0], GOAL_LATENT: b[GOAL_LATENT][0]},
                                  deterministic=True)
    assert single.shape == (1, A)
    assert policy.predict_action_chunk(b).shape == (B, 1, A)


class LinearEncoder:
    """Stands in for the VQ-VAE: images (B, 3, 4, 4) -> (B, D)."""

    def __init__(self):
        self.w = torch.randn(48, D, generator=torch.Generator().manual_seed(0))

    def encode(self, images):
        return images.float().flatten(1) @ self.w


def test_select_action_with_images_needs_an_encoder():
    policy = AWACPolicy(small_config())
    images = torch.rand(2, 3, 4, 4)
    with pytest.raises(UserError, match="vqvae_path"):
        policy.select_action({OBS_IMAGE: images, GOAL_LATENT: torch.zeros(2, D)})
    policy.set_encoder(LinearEncoder())
    policy.eval()
    from_images = policy.select_action({OBS_IMAGE: images, GOAL_IMAGE: images})
    z = LinearEncoder().encode(images)
    from_latents = policy.select_action({OBS_LATENT: z, GOAL_LATENT: z})
    torch.testing.assert_close(from_images, from_latents)
    assert "_encoder" not in " ".join(policy.state_dict())  # the encoder is not saved with the policy


def test_select_action_with_a_saved_vqvae(tmp_path):
    from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    torch.manual_seed(0)
    vqvae = VQVAEPolicy(VQVAEConfig(device="cpu"))
    vqvae.save_pretrained(tmp_path / "vqvae")
    policy = AWACPolicy(AWACConfig(device="cpu", policy_hidden=[16], q_hidden=[16], vqvae_path=str(tmp_path / "vqvae")))
    policy.eval()
    frame = torch.randint(0, 256, (48, 48, 3), dtype=torch.uint8)  # one raw HWC camera frame
    goal = torch.rand(1, 3, 48, 48)
    a = policy.select_action({OBS_IMAGE: frame, GOAL_IMAGE: goal})
    z, z_g = vqvae.encode(frame[None]), vqvae.encode(goal)
    torch.testing.assert_close(a, policy.select_action({OBS_LATENT: z, GOAL_LATENT: z_g}))


def test_bad_inputs_are_named():
    policy = AWACPolicy(small_config())
    b = batch()
    with pytest.raises(UserError, match=NEXT_OBS_LATENT):
        policy.forward({k: v for k, v in b.items() if k != NEXT_OBS_LATENT})
    with pytest.raises(UserError, match=GOAL_LATENT):
        policy.forward(b | {GOAL_LATENT: torch.zeros(B, D + 1)})
    with pytest.raises(UserError, match="NaN"):
        policy.select_action({OBS_LATENT: torch.full((1, D), float("nan")), GOAL_LATENT: torch.zeros(1, D)})
    with pytest.raises(ValueError, match="action_dim"):
        from lerobot.configs.types import FeatureType, PolicyFeature

        AWACPolicy(small_config(output_features={ACTION: PolicyFeature(FeatureType.ACTION, (7,))}))
    with pytest.raises(ValueError, match="target_action"):
        small_config(target_action="max")


def test_make_policy_from_a_lerobot_dataset(tiny_dataset):
    from lerobot.datasets.lerobot_dataset import LeRobotDatasetMetadata
    from lerobot.policies.factory import make_policy

    meta = LeRobotDatasetMetadata("val-test/models", root=tiny_dataset)
    cfg = make_policy_config("val_awac", device="cpu", policy_hidden=[16], q_hidden=[16])
    policy = make_policy(cfg, ds_meta=meta)
    assert isinstance(policy, AWACPolicy) and policy.config.output_features[ACTION].shape == (4,)
    policy.set_encoder(LinearEncoder48())
    policy.eval()
    frame = torch.rand(1, 3, 48, 48)
    assert policy.select_action({OBS_IMAGE: frame, GOAL_IMAGE: frame}).shape == (1, 4)
    bad = make_policy_config("val_awac", device="cpu", action_dim=3, policy_hidden=[16], q_hidden=[16])
    with pytest.raises(ValueError, match="action_dim"):
        make_policy(bad, ds_meta=meta)


class LinearEncoder48:
    """Images (B, 3, 48, 48) -> (B, 720)."""

    def encode(self, images):
        return torch.nn.functional.avg_pool2d(images.float(), 4).flatten(1).repeat(1, 2)[:, :720]


def test_bf16_gradients_reach_every_parameter_and_match_fp32(bf16_everywhere):
    # Regression: a no_grad forward inside the same autocast region cached weight casts without
    # autograd history, so under bf16 the policy trunk silently got no gradient at all.
    torch.manual_seed(0)
    policy = AWACPolicy(small_config(target_action="mean", q_max=None))
    b = batch()
    grads = {}
    for bf16 in (False, True):
        policy.config.bf16 = bf16
        policy.zero_grad(set_to_none=True)
        policy.loss_terms(b)[0].backward()
        grads[bf16] = {n: p.grad for n, p in policy.named_parameters() if p.requires_grad}
    for name, g32 in grads[False].items():
        g16 = grads[True][name]
        assert g16 is not None, f"{name} gets no gradient under bf16"
        cos = torch.nn.functional.cosine_similarity(g32.flatten(), g16.flatten(), dim=0)
        assert cos > 0.98, (name, float(cos))


# ------------------------------------------------------------------ the conv trunk over code grids

C, G = 2, 3  # a (2, 3, 3) code grid: latent_dim 18


def grid_batch(seed: int = 0, b: int = B) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    out = batch(seed, b)
    for key in (OBS_LATENT, NEXT_OBS_LATENT, GOAL_LATENT):
        out[key] = torch.randn(b, C * G * G, generator=g)
    return out


def conv_config(**kw) -> AWACConfig:
    base = dict(latent_dim=C * G * G, trunk="conv", grid_channels=C, conv_channels=[4, 6], conv_features=8)
    return small_config(**(base | kw))


def test_conv_trunk_reads_the_latent_and_the_goal_as_stacked_code_grids():
    torch.manual_seed(0)
    policy = AWACPolicy(conv_config())
    assert policy.pi.grid is not None and policy.q.grid is not None and policy.pi.grid is not policy.q.grid
    seen = []
    policy.pi.grid.convs[0].register_forward_pre_hook(lambda m, args: seen.append(args[0]))
    b = grid_batch()
    policy.eval()
    policy.select_action(b)
    # z is the VQ-VAE's channel-first flattening of its (C, G, G) grid (indices_to_latent): the first
    # conv sees z's channels, then z_g's, at the same cells.
    expected = torch.cat([b[OBS_LATENT].view(B, C, G, G), b[GOAL_LATENT].view(B, C, G, G)], dim=1)
    torch.testing.assert_close(seen[0], expected)
    assert policy.pi.grid.convs[2].stride == (2, 2)  # the second conv halves the grid: 3 -> 2


def test_conv_trunk_trains_every_parameter_moves_its_target_and_round_trips(tmp_path):
    torch.manual_seed(0)
    policy = AWACPolicy(conv_config())
    assert any(k.startswith("q_target.grid.") for k in policy.state_dict())
    step_and_check_every_parameter(policy, grid_batch())
    policy.save_pretrained(tmp_path / "ckpt")
    loaded = AWACPolicy.from_pretrained(tmp_path / "ckpt")
    assert loaded.config.trunk == "conv" and loaded.config.conv_channels == [4, 6]
    policy.eval()
    b = grid_batch(5)
    assert torch.equal(policy.select_action(b), loaded.select_action(b))


def test_trunk_options_are_checked():
    with pytest.raises(ValueError, match="trunk must be 'mlp' or 'conv'"):
        small_config(trunk="cnn")
    with pytest.raises(ValueError, match="latent_dim = grid_channels x G x G"):
        small_config(trunk="conv", latent_dim=6, grid_channels=5)  # the CCRIG-like flat latent
    with pytest.raises(ValueError, match="conv_channels"):
        conv_config(conv_features=0)
    assert AWACConfig(device="cpu", trunk="conv").grid_side == 12  # the VQ-VAE's 720 = 5 x 12 x 12


def test_exploration_scale_scales_the_sampled_noise_and_zero_acts_with_the_mean():
    """Sampled actions are mu + scale x sigma x noise; eval mode (the mean) ignores the scale."""
    torch.manual_seed(0)
    policy = AWACPolicy(small_config(log_std_init=-1.0)).train()
    with torch.no_grad():
        policy.pi.mean_head.weight.mul_(1e-3)  # a mean well inside [-1, 1], so no action is clipped
    b = batch(b=4096)
    with torch.no_grad():
        mu, log_std = policy.pi(policy.state(b[OBS_LATENT], b[GOAL_LATENT]))
    spread = {}
    for scale in (1.0, 0.25, 0.0):
        policy.config.exploration_scale = scale
        spread[scale] = (policy.select_action(b) - mu).std(0)
    sigma = log_std.exp()
    torch.testing.assert_close(spread[1.0], sigma, rtol=0.05, atol=0)  # 4,096 samples: ~1% error
    torch.testing.assert_close(spread[0.25], 0.25 * sigma, rtol=0.05, atol=0)
    assert torch.equal(spread[0.0], torch.zeros_like(sigma))
    policy.config.exploration_scale = 0.25
    assert torch.equal(policy.eval().select_action(b), mu.clamp(-1, 1))
    with pytest.raises(ValueError, match="exploration_scale must be >= 0"):
        small_config(exploration_scale=-0.5)


def test_input_noise_reaches_only_the_policy_loss_with_its_scale():
    torch.manual_seed(0)
    clean = AWACPolicy(small_config(target_action="mean", q_max=None, beta=1e6))
    noisy = AWACPolicy(small_config(target_action="mean", q_max=None, beta=1e6, input_noise=0.5))
    noisy.load_state_dict(clean.state_dict())
    b = batch()
    _, ref = clean.loss_terms(b)
    torch.manual_seed(1)
    _, first = noisy.loss_terms(b)
    torch.manual_seed(2)
    _, second = noisy.loss_terms(b)
    # the critics read clean latents: the same critic loss; the policy reads fresh noise on each call
    torch.testing.assert_close(first["loss_q"], ref["loss_q"])
    assert first["loss_pi"] != ref["loss_pi"] and first["loss_pi"] != second["loss_pi"]
    # the loss is the one of pi at (z + n, z_g + n'), with n ~ N(0, 0.5^2) per dimension
    torch.manual_seed(1)
    n = 0.5 * torch.randn_like(b[OBS_LATENT]), 0.5 * torch.randn_like(b[GOAL_LATENT])
    mu, log_std = clean.pi(torch.cat([b[OBS_LATENT] + n[0], b[GOAL_LATENT] + n[1]], -1))
    expected = -torch.distributions.Normal(mu, log_std.exp()).log_prob(b[ACTION]).sum(-1).mean()
    torch.testing.assert_close(first["loss_pi"], expected.detach())
    # acting reads the clean latents
    noisy.eval()
    obs = {OBS_LATENT: b[OBS_LATENT], GOAL_LATENT: b[GOAL_LATENT]}
    torch.testing.assert_close(noisy.select_action(obs, deterministic=True), clean.eval().select_action(obs, deterministic=True))


def test_without_critics_the_policy_loss_is_cloning_and_the_critics_stay_put(tmp_path):
    torch.manual_seed(0)
    awac = AWACPolicy(small_config(beta=1e6))
    bc = AWACPolicy(small_config(critic=False))
    bc.load_state_dict(awac.state_dict())
    b = batch()
    loss, stats = bc.loss_terms(b)
    assert set(stats) == {"loss_pi", "log_pi_mean", "log_std_mean"}
    # the loss is -E[log pi(a | s)]: AWAC's policy loss with every weight 1 (beta -> inf)
    mu, log_std = awac.pi(torch.cat([b[OBS_LATENT], b[GOAL_LATENT]], -1))
    expected = -torch.distributions.Normal(mu, log_std.exp()).log_prob(b[ACTION]).sum(-1).mean()
    torch.testing.assert_close(loss, expected)
    _, ref = awac.loss_terms(b)
    torch.testing.assert_close(loss, ref["loss_pi"], rtol=1e-4, atol=1e-4)
    # and so are its gradients on the policy; no critic, online or target, changes in an update
    before = {k: v.clone() for k, v in bc.state_dict().items()}
    opt = bc.config.get_optimizer_preset().build(bc.get_optim_params())
    loss.backward()
    assert all(p.grad is None for p in bc.q.parameters())
    opt.step()
    bc.update()
    after = bc.state_dict()
    for k in before:
        moved = not torch.equal(before[k], after[k])
        assert moved == k.startswith("pi."), f"{k}: moved={moved}"
    # the setting travels with the checkpoint
    bc.save_pretrained(tmp_path)
    assert AWACPolicy.from_pretrained(tmp_path).config.critic is False
