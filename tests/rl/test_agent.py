"""GoalReachingAgent: acting from latents, and ending its episode at its goal (stop_within)."""

import gymnasium as gym
import numpy as np
import pytest
import torch

from val_lerobot import constants as K
from val_lerobot.rl.agent import GoalReachingAgent
from val_lerobot.rollout import rollout
from val_lerobot.testing.fake_env import FAKE_ENV_ID


class CountingSpace:
    """A latent space whose k-th encoded frame of an episode is the 1-d latent [k]."""

    def __init__(self):
        self.calls = 0

    def encode(self, x, x0):
        z = torch.tensor([[float(self.calls)]])
        self.calls += 1
        return z


class ConstantPolicy:
    def select_action(self, batch, deterministic=True):
        assert batch[K.OBS_LATENT].shape == batch[K.GOAL_LATENT].shape == (1, 1)
        return torch.full((1, 4), 0.1)


def _run(goal: float, stop_within, max_steps: int = 10):
    env = gym.make(FAKE_ENV_ID, image_size=16, max_episode_steps=100)
    agent = GoalReachingAgent(ConstantPolicy(), CountingSpace(), torch.tensor([goal]), stop_within=stop_within)
    return rollout(env, agent, max_steps, scene_seed=0)


def test_agent_stops_at_the_first_frame_within_reach_of_its_goal():
    ep = _run(goal=3.0, stop_within=0.5)  # frames o_0, o_1, ... encode to 0, 1, ...: o_3 is the goal
    assert ep.stopped and ep.num_steps == 3
    np.testing.assert_allclose(ep.actions, 0.1)
    ep = _run(goal=3.0, stop_within=1.5)  # o_2 is within 1.5 of 3 already
    assert ep.stopped and ep.num_steps == 2


def test_agent_acts_at_least_once_and_runs_on_without_stop_within():
    ep = _run(goal=0.0, stop_within=0.5)  # o_0 is the goal itself: it still acts first, then never returns
    assert not ep.stopped and ep.num_steps == 10
    ep = _run(goal=3.0, stop_within=None)
    assert not ep.stopped and ep.num_steps == 10
    with pytest.raises(ValueError, match="positive latent distance"):
        GoalReachingAgent(ConstantPolicy(), CountingSpace(), torch.tensor([0.0]), stop_within=0.0)


def test_agent_that_keeps_going_notes_its_stop_and_acts_to_the_horizon():
    env = gym.make(FAKE_ENV_ID, image_size=16, max_episode_steps=100)
    agent = GoalReachingAgent(ConstantPolicy(), CountingSpace(), torch.tensor([3.0]), stop_within=0.5, keep_going=True)
    ep = rollout(env, agent, 10, scene_seed=0)
    assert not ep.stopped and ep.num_steps == 10 and agent.stop_step == 3  # o_3 was within reach; it acted on
    ep = rollout(env, agent, 10, scene_seed=0)  # a new episode forgets the last one's stop
    assert agent.stop_step is None  # CountingSpace counts on across episodes: no frame comes within 0.5 of 3 now
