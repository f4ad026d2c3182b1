"""AWAC end to end on a point mass whose latent is its position: offline on random data, then online."""

from __future__ import annotations

import torch

from val_lerobot.constants import GOAL_LATENT, OBS_LATENT
from val_lerobot.policies.awac.configuration_awac import AWACConfig
from val_lerobot.policies.awac.modeling_awac import AWACPolicy
from val_lerobot.rl import (
    AWACUpdater,
    EpisodeLatents,
    LatentReplayBuffer,
    OnlineConfig,
    RelabelConfig,
    RewardConfig,
    TransitionSampler,
    train_offline,
    train_online,
)
from val_lerobot.rl.toy import PointMass, random_actor

RADIUS = 0.15  # reward epsilon = success radius (latent distance = position distance)


def make(seed: int = 0):
    torch.manual_seed(seed)
    pm = PointMass(latent_dim=2)
    gen = torch.Generator().manual_seed(seed)
    data = pm.random_data(n_episodes=200, length=25, generator=gen)
    buf = LatentReplayBuffer.from_arrays(data["z"], data["episode_index"], data["actions"], capacity=10_000)
    cfg = AWACConfig(device="cpu", latent_dim=2, action_dim=2, policy_hidden=[64, 64], q_hidden=[64, 64],
                     bf16=False, batch_size=128, policy_lr=1e-3, q_lr=1e-3)
    policy = AWACPolicy(cfg)
    # prior data has no goals to keep and this toy has no affordance model: hindsight + buffer states
    sampler = TransitionSampler(buf, cfg.batch_size, RelabelConfig(keep=0.0, future=0.7, affordance=0.0, rollout=0.3),
                                RewardConfig(epsilon=RADIUS), generator=gen)
    return pm, buf, policy, sampler


def greedy(policy):
    return lambda z, z_g: policy.select_action({OBS_LATENT: z, GOAL_LATENT: z_g}, deterministic=True)


def test_offline_awac_on_random_data_reaches_goals_better_than_random():
    pm, _, policy, sampler = make()
    before = pm.success_rate(greedy(policy), 400, 30, RADIUS, torch.Generator().manual_seed(1))
    train_offline(AWACUpdater(policy), sampler, steps=600, progress=False)
    after = pm.success_rate(greedy(policy), 400, 30, RADIUS, torch.Generator().manual_seed(1))
    chance = pm.success_rate(random_actor(torch.Generator().manual_seed(2)), 400, 30, RADIUS,
                             torch.Generator().manual_seed(1))
    assert chance < 0.05 and before < 0.1
    assert after > 0.3 and after > 5 * chance, (before, after, chance)


def test_online_phase_appends_episodes_with_goals_and_updates():
    pm, buf, policy, sampler = make()
    updater = AWACUpdater(policy)
    gen = torch.Generator().manual_seed(3)

    def collect() -> EpisodeLatents:  # one rollout of the stochastic policy towards a random goal
        policy.train()
        p, goal = torch.rand(1, 2, generator=gen) * 2 - 1, torch.rand(1, 2, generator=gen) * 2 - 1
        zs, actions = [], []
        for _ in range(20):
            z = pm.encode(p)
            a = policy.select_action({OBS_LATENT: z, GOAL_LATENT: pm.encode(goal)})
            zs.append(z[0]), actions.append(a[0])
            p = pm.move(p, a)
        return EpisodeLatents(torch.stack(zs), torch.stack(actions), goal=pm.encode(goal)[0])

    frames, episodes = len(buf), buf.next_episode_id
    seen = []
    steps = train_online(updater, buf, sampler, collect, OnlineConfig(env_steps=50, updates_per_env_step=0.5),
                         on_episode=lambda n, ep, stats: seen.append((n, stats)), progress=False)
    assert steps == 57 and [n for n, _ in seen] == [19, 38, 57]  # 3 episodes of 20 frames = 19 transitions
    assert updater.num_updates == 28  # floor(0.5 * 57), the fraction carried between episodes
    assert len(buf) == frames + 60 and buf.next_episode_id == episodes + 3
    has_goal, _ = buf.kept_goals(torch.tensor([frames, frames + 59]))
    assert has_goal.all()
