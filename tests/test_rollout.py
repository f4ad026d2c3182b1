"""The one rollout loop: T+1 observations, the policy protocol, early stop, bad actions."""

import gymnasium as gym
import numpy as np
import pytest

from val_lerobot.errors import UserError
from val_lerobot.rollout import rollout
from val_lerobot.testing.fake_env import FAKE_ENV_ID


class Scripted:
    def __init__(self, actions):
        self.actions = list(actions)
        self.resets = 0

    def reset(self, obs, info):
        self.resets += 1
        self.t = 0

    def act(self, obs, info):
        a = self.actions[self.t % len(self.actions)]
        self.t += 1
        return a


def test_episode_holds_every_observation_and_action():
    env = gym.make(FAKE_ENV_ID, image_size=16, max_episode_steps=100)
    policy = Scripted([np.array([1, 0, 0, 1], np.float32), np.array([0, -1, 0, -1], np.float32)])
    ep = rollout(env, policy, max_steps=5, scene_seed=42)
    assert policy.resets == 1 and ep.num_steps == 5 and ep.scene_seed == 42
    assert ep.images.shape == (6, 16, 16, 3) and ep.states.shape == (6, 4) and ep.actions.shape == (5, 4)
    assert len(ep.infos) == 6 and ep.infos[0]["scene_seed"] == 42
    np.testing.assert_allclose(ep.states[1, :3] - ep.states[0, :3], [0.05, 0, 0], atol=1e-6)
    np.testing.assert_array_equal(ep.final_observation["image"], ep.images[-1])
    again = rollout(env, policy, max_steps=5, scene_seed=42)
    np.testing.assert_array_equal(again.images, ep.images)


def test_truncation_and_on_step_end_the_episode():
    env = gym.make(FAKE_ENV_ID, image_size=16, max_episode_steps=3)
    ep = rollout(env, Scripted([np.zeros(4, np.float32)]), max_steps=10, scene_seed=0)
    assert ep.num_steps == 3 and ep.truncated
    env = gym.make(FAKE_ENV_ID, image_size=16, max_episode_steps=100)
    seen = []
    ep = rollout(env, Scripted([np.zeros(4, np.float32)]), 10, 0, on_step=lambda t, *_: seen.append(t) or t == 1)
    assert ep.num_steps == 2 and seen == [0, 1] and not ep.truncated


def test_bad_actions_are_refused_or_clipped():
    env = gym.make(FAKE_ENV_ID, image_size=16)
    with pytest.raises(UserError, match="shape \\(3,\\) at step 0"):
        rollout(env, Scripted([np.zeros(3)]), 4, 0)
    with pytest.raises(UserError, match="non-finite action"):
        rollout(env, Scripted([np.array([0, np.nan, 0, 0])]), 4, 0)
    ep = rollout(env, Scripted([np.array([2.0, -3.0, 0.5, 1.0])]), 2, 0)
    assert ep.actions.dtype == np.float32 and ep.actions[0].tolist() == [1.0, -1.0, 0.5, 1.0]


class StopsAfter(Scripted):
    """Returns None (ends its episode) once it has acted `n` times."""

    def __init__(self, n):
        super().__init__([np.zeros(4, np.float32)])
        self.n = n

    def act(self, obs, info):
        return None if self.t >= self.n else super().act(obs, info)


def test_a_policy_may_end_its_episode_after_its_first_action():
    env = gym.make(FAKE_ENV_ID, image_size=16, max_episode_steps=100)
    ep = rollout(env, StopsAfter(3), max_steps=10, scene_seed=0)
    assert ep.stopped and ep.num_steps == 3 and len(ep.images) == 4 and not ep.truncated
    ep = rollout(env, StopsAfter(10), max_steps=10, scene_seed=0)
    assert not ep.stopped and ep.num_steps == 10
    with pytest.raises(UserError, match="before its first action"):
        rollout(env, StopsAfter(0), max_steps=10, scene_seed=0)
