"""The sparse latent reward r = -1[ ||z' - z_g||_2 > eps ] and its done flag."""

from __future__ import annotations

import pytest
import torch

from val_lerobot.rl import RewardConfig, episode_done, latent_reward
from val_lerobot.rl.reward import consecutive_distance


def test_reward_threshold_on_the_l2_distance():
    z_goal = torch.zeros(5, 720)
    z_next = torch.zeros(5, 720)
    z_next[:, 0] = torch.tensor([0.0, 3.9, 4.0, 4.1, 100.0])  # distance along one axis
    assert latent_reward(z_next, z_goal, 4.0).tolist() == [0.0, 0.0, 0.0, -1.0, -1.0]  # ">": 4.0 counts as reached
    spread = torch.full((1, 720), 4.0 / 720**0.5 * 1.01)  # L2 (not L_inf or L1): just over eps
    assert latent_reward(spread, torch.zeros(1, 720), 4.0).tolist() == [-1.0]
    assert RewardConfig().epsilon == 4.0


def test_done_is_the_env_terminal_unless_terminating_on_goal():
    r = torch.tensor([0.0, -1.0, 0.0, -1.0])
    terminal = torch.tensor([False, False, True, True])
    assert episode_done(r, terminal, False).tolist() == [0.0, 0.0, 1.0, 1.0]
    assert episode_done(r, terminal, True).tolist() == [1.0, 0.0, 1.0, 1.0]


def test_consecutive_distance_is_the_median_step_within_episodes():
    # episode 0 steps 1, 2, 3 along one axis; episode 1 steps 10; the jump between episodes is not a step
    z = torch.zeros(6, 720)
    z[:, 0] = torch.tensor([0.0, 1.0, 3.0, 6.0, 100.0, 110.0])
    episode = torch.tensor([0, 0, 0, 0, 1, 1])
    assert consecutive_distance(z, episode) == 2.5  # median of 1, 2, 3, 10
    assert consecutive_distance(z, episode, quantile=0.0) == 1.0
    with pytest.raises(ValueError, match="consecutive frames"):
        consecutive_distance(z[:2], torch.tensor([0, 1]))
