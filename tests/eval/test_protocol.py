"""The evaluation protocol: scenes by rule, noisy goals per scene, scoring at the horizon and at the stop,
and paired intervals over units."""

import gymnasium as gym
import numpy as np
import pytest
import torch

import val_lerobot.sim  # noqa: F401
from val_lerobot.constants import GYM_ENV_ID
from val_lerobot.errors import UserError
from val_lerobot.eval.goals import Goal, goals_per_scene, scene_tasks
from val_lerobot.eval.protocol import evaluation_scenes, paired_bootstrap
from val_lerobot.eval.success import run_goals, summarize
from val_lerobot.rl.agent import GoalReachingAgent
from val_lerobot.testing.fake_env import FAKE_ENV_ID

TASKS3 = ["open_drawer", "press_button", "lift_object"]


@pytest.fixture(scope="module")
def env():
    e = gym.make(GYM_ENV_ID, image_size=48)
    yield e
    e.close()


def test_evaluation_scenes_are_the_first_evaluation_seeds_affording_every_task(env):
    scenes = evaluation_scenes(env, TASKS3, 3)
    assert len(scenes) == 3 and scenes[0] >= 1_900_000
    for seed in range(1_900_000, scenes[-1] + 1):  # none skipped that qualifies, none taken that does not
        assert (seed in scenes) == (set(TASKS3) <= set(scene_tasks(env, seed)))
    with pytest.raises(UserError, match="evaluation scenes start at"):
        evaluation_scenes(env, TASKS3, 1, start=1_000_000)  # a development scene


def test_noisy_goals_are_distinct_and_a_scene_has_the_same_goals_whatever_is_beside_it(env):
    a, b = evaluation_scenes(env, ["press_button"], 2)
    plain = goals_per_scene(env, [a], 2, ["press_button"])
    assert np.array_equal(plain[0].image, plain[1].image)  # a noiseless expert repeats its outcome
    noisy = goals_per_scene(env, [a, b], 2, ["press_button"], noise=0.1)
    assert [g.scene_seed for g in noisy] == [a, a, b, b]
    assert not np.array_equal(noisy[0].image, noisy[1].image)
    alone = goals_per_scene(env, [b], 2, ["press_button"], noise=0.1)
    assert all(np.array_equal(x.image, y.image) for x, y in zip(alone, noisy[2:]))
    with pytest.raises(UserError, match="affords task"):
        goals_per_scene(env, [a], 1, ["no_such_task"])


class Counting:
    """The k-th frame of an episode encodes to [k]."""

    def encode(self, x, x0):
        self.k = getattr(self, "k", -1) + 1
        return torch.tensor([[float(self.k)]])


class Up:
    def select_action(self, batch, deterministic=True):
        return torch.tensor([[0.0, 0.0, 1.0, -1.0]])  # the fake env's "drawer_opening" (ee z) grows each step


def test_one_episode_is_scored_at_the_horizon_and_at_the_agents_own_stop(monkeypatch):
    from val_lerobot.sim import tasks

    fake = gym.make(FAKE_ENV_ID, image_size=16, max_episode_steps=100)
    # success: the drawer_opening entry within 1e-4 of the goal's, i.e. exactly at frame 3 of the episode
    monkeypatch.setitem(tasks.TASKS, "open_drawer",
                        tasks.Task("open_drawer", "fake", lambda s: True, lambda g, s: abs(float(s[0]) - float(g[0])) < 1e-4,
                                   lambda s: True))
    obs, _ = fake.reset(options={"scene_seed": 0})
    z0 = float(obs["env_state"][0])
    for _ in range(3):
        obs, *_ = fake.step(np.array([0.0, 0.0, 1.0, -1.0], np.float32))
    goal = Goal("open_drawer", 0, 0, np.zeros((16, 16, 3), np.uint8), np.asarray(obs["env_state"]))
    assert float(goal.env_state[0]) != z0

    def agent(g, keep_going):
        return GoalReachingAgent(Up(), Counting(), torch.tensor([3.0]), stop_within=0.5, keep_going=keep_going)

    went_on = run_goals(fake, lambda g: agent(g, True), [goal], 10)[0]
    assert (went_on.steps, went_on.stop_step, went_on.stopped) == (10, 3, True)
    assert went_on.success_at_stop and not went_on.success  # at its stop the state matched; 7 steps later not
    stopped = run_goals(fake, lambda g: agent(g, False), [goal], 10)[0]
    assert (stopped.steps, stopped.success, stopped.success_at_stop) == (3, True, None)
    s = summarize([went_on])
    assert s["open_drawer"]["success_rate"] == 0.0 and s["open_drawer"]["success_rate_at_stop"] == 1.0
    assert s["mean"] == {"success_rate": 0.0, "success_rate_at_stop": 1.0}


def test_the_paired_bootstrap_resamples_units_not_episodes():
    r = paired_bootstrap([0.5, 0.5, 0.5], [0.2, 0.2, 0.2])
    assert r["mean"] == pytest.approx(0.3) and r["low"] == pytest.approx(0.3) and r["high"] == pytest.approx(0.3)
    r = paired_bootstrap([1.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0])
    assert r["low"] < 0.5 < r["high"] and r["units"] == 4
    with pytest.raises(ValueError):
        paired_bootstrap([1.0], [1.0, 2.0])
