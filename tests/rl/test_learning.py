"""AWAC end to end on a point mass whose latent is its position: offline on random data, then online."""

from __future__ import annotations

import pytest
import torch

from val_lerobot.constants import GOAL_LATENT, OBS_LATENT
from val_lerobot.policies.awac.configuration_awac import AWACConfig
from val_lerobot.policies.awac.modeling_awac import AWACPolicy
from val_lerobot.rl import (
    AWACUpdater,
    LatentReplayBuffer,
    PracticeProgress,
    RelabelConfig,
    RewardConfig,
    TransitionSampler,
    practice_online,
    train_offline,
)
from val_lerobot.rl.practice import PracticeTask
from val_lerobot.rl.toy import PointMass, random_actor
from val_lerobot.rollout import Episode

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


class PointMassPractice:
    """Practice rounds on the point mass: `workers` episodes of 20 frames per round, the stochastic policy
    rolled out from a random start towards the task's goal (the interface of rl.practice.Practice)."""

    def __init__(self, pm, policy, workers: int):
        self.pm, self.policy, self.workers = pm, policy, workers
        self.gen = torch.Generator().manual_seed(3)

    def round(self, tasks):
        out = []
        for task in tasks:
            self.policy.train()
            p = torch.rand(1, 2, generator=self.gen) * 2 - 1
            zs, actions = [self.pm.encode(p)[0]], []
            for _ in range(19):
                a = self.policy.select_action({OBS_LATENT: self.pm.encode(p), GOAL_LATENT: task.goal[None]})
                actions.append(a[0])
                p = self.pm.move(p, a)
                zs.append(self.pm.encode(p)[0])
            ep = Episode({}, torch.stack(actions).numpy(), torch.zeros(19).numpy(), False, False, task.scene)
            out.append((ep, torch.stack(zs)))
        return out


@pytest.mark.parametrize("workers", [1, 2])
def test_online_loop_stores_episodes_with_goals_and_makes_the_updates_they_owe(workers):
    pm, buf, policy, sampler = make()
    updater = AWACUpdater(policy)
    gen = torch.Generator().manual_seed(4)
    asked, seen, rounds = [], [], []

    def next_task(i):
        asked.append(i)
        return PracticeTask(0, pm.encode(torch.rand(1, 2, generator=gen) * 2 - 1)[0], i, 19)

    frames, episodes = len(buf), buf.next_episode_id
    done = practice_online(PointMassPractice(pm, policy, workers), updater, sampler, buf, env_steps=50,
                           updates_per_env_step=0.5, epsilon=RADIUS, next_task=next_task,
                           on_episode=lambda d: seen.append((d.index, d.env_steps)) or {"i": d.index},
                           on_round=lambda r, now: rounds.append((r.start, [row["i"] for row in r.rows], now.env_steps)),
                           show_progress=False)
    # 3 episodes of 20 frames = 19 transitions each; with 2 workers the second round's second episode
    # would pass the budget of 50 and is dropped
    assert (done.episodes, done.env_steps) == (3, 57) and seen == [(0, 19), (1, 38), (2, 57)]
    assert asked == ([0, 1, 2] if workers == 1 else [0, 1, 2, 3])
    assert rounds == ([(0, [0], 19), (19, [1], 38), (38, [2], 57)] if workers == 1 else [(0, [0, 1], 38), (38, [2], 57)])
    assert updater.num_updates == 28  # floor(0.5 * 57), the fraction carried between rounds
    assert len(buf) == frames + 60 and buf.next_episode_id == episodes + 3
    has_goal, _ = buf.kept_goals(torch.tensor([frames, frames + 59]))
    assert has_goal.all()


def test_online_loop_resumes_where_its_progress_says():
    pm, buf, policy, sampler = make()
    updater = AWACUpdater(policy)
    asked = []

    def next_task(i):
        asked.append(i)
        return PracticeTask(0, torch.zeros(2), i, 19)

    done = practice_online(PointMassPractice(pm, policy, 1), updater, sampler, buf, env_steps=50,
                           updates_per_env_step=1.0, epsilon=RADIUS, next_task=next_task,
                           progress=PracticeProgress(episodes=2, env_steps=38), show_progress=False)
    assert asked == [2] and (done.episodes, done.env_steps) == (3, 57) and updater.num_updates == 19


def test_the_prior_only_control_makes_the_same_updates_and_stores_no_practice():
    """online.learn_from_practice=false: the episodes run and are seen, the updates are owed as in practice,
    and the buffer holds only what it held before (the prior data)."""
    pm, buf, policy, sampler = make()
    updater = AWACUpdater(policy)
    frames, episodes = len(buf), buf.next_episode_id
    seen = []
    done = practice_online(PointMassPractice(pm, policy, 1), updater, sampler, buf, env_steps=50,
                           updates_per_env_step=1.0, epsilon=RADIUS, next_task=lambda i: PracticeTask(0, torch.zeros(2), i, 19),
                           on_episode=lambda d: seen.append(d.index), show_progress=False, learn_from_practice=False)
    assert (done.episodes, done.env_steps) == (3, 57) and seen == [0, 1, 2]
    assert updater.num_updates == 57
    assert len(buf) == frames and buf.next_episode_id == episodes
