"""online.prior_actions=offline_policy: prior rows clone the frozen offline policy's mean, practice rows their actions."""

import torch

from val_lerobot.constants import ACTION, GOAL_LATENT, OBS_LATENT
from val_lerobot.policies.awac.configuration_awac import AWACConfig
from val_lerobot.policies.awac.modeling_awac import POLICY_TARGET_ACTION, AWACPolicy
from val_lerobot.rl import LatentReplayBuffer
from val_lerobot.rl.anchor import AnchoredBatches
from val_lerobot.rl.relabel import RelabelConfig, TransitionSampler
from val_lerobot.rl.update import AWACUpdater


def test_prior_rows_clone_the_frozen_policy_and_practice_rows_their_actions(tagged):
    torch.manual_seed(0)
    buffer = LatentReplayBuffer(200, 4, 2)
    for e in range(3):  # prior episodes 0-2, actions +1
        buffer.add_episode(tagged.episode(e, 20), torch.ones(20, 2))
    first_practice = buffer.next_episode_id
    buffer.add_episode(tagged.episode(9, 20), -torch.ones(20, 2))  # a practice episode, actions -1
    policy = AWACPolicy(AWACConfig(device="cpu", latent_dim=4, action_dim=2, policy_hidden=[16], q_hidden=[16],
                                   bf16=False, beta=1e6))
    sampler = TransitionSampler(buffer, 64, RelabelConfig(keep=0.0, future=1.0, affordance=0.0, rollout=0.0),
                                generator=torch.Generator().manual_seed(1), recent_fraction=0.5,
                                recent_from=first_practice)
    anchored = AnchoredBatches(sampler, policy, first_practice)
    batch = anchored.sample()
    practice = batch[OBS_LATENT][:, 0] == 9
    assert 0 < practice.sum() < 64
    with torch.no_grad():
        anchor_mu = policy.pi(torch.cat([batch[OBS_LATENT], batch[GOAL_LATENT]], -1))[0]
    torch.testing.assert_close(batch[POLICY_TARGET_ACTION][~practice], anchor_mu[~practice])
    torch.testing.assert_close(batch[POLICY_TARGET_ACTION][practice], batch[ACTION][practice])
    assert (batch[ACTION][~practice] == 1).all()  # the critics still see the recorded actions

    # Trained on anchored batches, the policy learns the practice rows' action and keeps the start's
    # behaviour on prior states; on plain batches the same updates move it to the prior's recorded +1.
    def states(e):  # each frame before the last, with the episode's last frame as its goal
        z = tagged.episode(e, 20)
        return torch.cat([z[:-1], z[-1:].expand(19, -1)], -1)

    with torch.no_grad():
        before = policy.pi(states(1))[0].clone()
    start = {k: v.clone() for k, v in policy.state_dict().items()}
    moved = {}
    for name, batches in (("anchored", anchored), ("plain", sampler)):
        policy.load_state_dict(start)
        torch.manual_seed(2)
        updater = AWACUpdater(policy)
        for _ in range(300):
            updater.step(batches.sample())
        with torch.no_grad():
            moved[name] = (policy.pi(states(1))[0] - before).abs().mean()
            if name == "anchored":
                assert policy.pi(states(9))[0].mean() < -0.7  # the practice episode's action is learnt
    assert moved["anchored"] < 0.5 * moved["plain"], moved  # measured: 0.34 against 0.86


def test_the_anchor_acts_in_bf16_where_bf16_is_native(tagged, monkeypatch):
    """state() is written in bf16 under config.bf16 on a bf16 CPU; the anchor must read it under autocast
    (it once called pi outside it and failed with "mat1 and mat2 must have the same dtype")."""
    from val_lerobot.policies.common import precision

    monkeypatch.setenv(precision.ENV_VAR, "on")  # as on a CPU with AVX512-BF16 or AMX
    buffer = LatentReplayBuffer(100, 4, 2)
    buffer.add_episode(tagged.episode(0, 20), torch.ones(20, 2))
    policy = AWACPolicy(AWACConfig(device="cpu", latent_dim=4, action_dim=2, policy_hidden=[16], q_hidden=[16],
                                   bf16=True, beta=1e6))
    sampler = TransitionSampler(buffer, 32, RelabelConfig(keep=0.0, future=1.0, affordance=0.0, rollout=0.0),
                                generator=torch.Generator().manual_seed(1))
    batch = AnchoredBatches(sampler, policy, buffer.next_episode_id).sample()  # every row is prior data
    with torch.no_grad():
        mu = policy.select_action({OBS_LATENT: batch[OBS_LATENT], GOAL_LATENT: batch[GOAL_LATENT]}, deterministic=True)
    assert batch[POLICY_TARGET_ACTION].dtype == torch.float32
    low, high = policy.config.action_low, policy.config.action_high  # select_action clamps to the action bounds
    torch.testing.assert_close(batch[POLICY_TARGET_ACTION].clamp(low, high), mu)  # the policy's own mean action
