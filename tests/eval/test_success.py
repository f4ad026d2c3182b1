"""Evaluation judges success from the simulator's predicates, whatever the learner believes."""

import gymnasium as gym
import numpy as np
import pytest

import val_lerobot.sim  # noqa: F401  registers the env
from val_lerobot import constants as K
from val_lerobot.errors import UserError
from val_lerobot.eval.goals import load_goals, make_goals, save_goals
from val_lerobot.eval.success import run_goals, summarize, wilson_interval
from val_lerobot.sim.experts import make_expert

SCENES = list(range(1_000_000, 1_000_012))


@pytest.fixture(scope="module")
def env():
    e = gym.make(K.GYM_ENV_ID, max_episode_steps=10_000)
    yield e
    e.close()


@pytest.fixture(scope="module")
def drawer_goals(env):
    return make_goals(env, SCENES, per_task=3, tasks=["open_drawer"])


class DoNothing:
    def reset(self, obs, info):
        pass

    def act(self, obs, info):
        return np.zeros(4, dtype=np.float32)


def test_goal_frame_chooses_where_the_hand_is_in_the_goal_image(env, drawer_goals):
    scene = [drawer_goals[0].scene_seed]
    left = make_goals(env, scene, per_task=1, tasks=["open_drawer"])[0]
    home = make_goals(env, scene, per_task=1, tasks=["open_drawer"], goal_frame="home")[0]
    obs, _ = env.reset(options={"scene_seed": scene[0]})
    def changed(a, b):  # pixels that differ by more than 8/255 in any channel
        return int((np.abs(a.astype(int) - b.astype(int)) > 8).any(-1).sum())

    assert changed(home.image, obs["image"]) > 20  # the open drawer shows with the hand parked out of view
    assert changed(left.image, home.image) > 20  # only one of them has the hand at the handle
    np.testing.assert_allclose(left.env_state, home.env_state, atol=0.03)  # the same drawer opening
    # "home" is each expert's own ending: lift_object still holds its object up (it never parks)
    lift = make_goals(env, SCENES, per_task=1, tasks=["lift_object"], goal_frame="home")
    assert len(lift) == 1 and lift[0].task == "lift_object"
    with pytest.raises(UserError, match="goal_frame='arm_up'; expected one of: at_object, home"):
        make_goals(env, scene, per_task=1, tasks=["open_drawer"], goal_frame="arm_up")


def test_a_policy_that_does_nothing_scores_zero_on_open_drawer(env, drawer_goals):
    assert len(drawer_goals) == 3 and all(g.task == "open_drawer" for g in drawer_goals)
    results = run_goals(env, lambda g: DoNothing(), drawer_goals, episode_steps=30)
    s = summarize(results)["open_drawer"]
    assert s["episodes"] == 3 and s["successes"] == 0 and s["ci95"][0] == 0.0


def test_the_expert_as_agent_reaches_its_own_goals(env, drawer_goals):
    results = run_goals(env, lambda g: make_expert(g.task, env, seed=g.expert_seed), drawer_goals, episode_steps=75)
    assert summarize(results)["open_drawer"]["successes"] == 3


def test_goal_images_show_the_outcome_and_round_trip(env, drawer_goals, tmp_path):
    g = drawer_goals[0]
    obs, _ = env.reset(options={"scene_seed": g.scene_seed})
    assert g.image.shape == (48, 48, 3) and not np.array_equal(g.image, obs[K.ENV_OBS_IMAGE])
    save_goals(tmp_path / "goals.npz", drawer_goals)
    back = load_goals(tmp_path / "goals.npz")
    assert [(b.task, b.scene_seed, b.expert_seed) for b in back] == [(d.task, d.scene_seed, d.expert_seed) for d in drawer_goals]
    np.testing.assert_array_equal(back[0].image, g.image)
    np.testing.assert_array_equal(back[0].robot_state, g.robot_state)  # the goal frame's hand pose, kept
    assert g.robot_state.shape == (4,) and not np.array_equal(g.robot_state, obs[K.ENV_OBS_STATE])


def test_wilson_interval():
    assert wilson_interval(0, 50)[0] == 0.0 and 0.05 < wilson_interval(0, 50)[1] < 0.09
    lo, hi = wilson_interval(45, 50)
    assert lo < 0.9 < hi and hi < 1.0
    assert wilson_interval(50, 50)[1] == 1.0


def test_start_noise_gives_each_goal_its_own_start_and_every_policy_the_same_one(env, drawer_goals):
    starts = []

    def record(goal, ep, ok):
        starts.append(np.asarray(ep.states[0][:3]))

    for _ in range(2):
        run_goals(env, lambda g: DoNothing(), drawer_goals, episode_steps=2, on_episode=record, start_noise=0.03)
    first, second = np.stack(starts[:3]), np.stack(starts[3:])
    np.testing.assert_array_equal(first, second)  # the same goal starts at the same place each evaluation
    assert min(np.linalg.norm(first[i] - first[j]) for i in range(3) for j in range(i)) > 1e-3  # and goals differ
    from val_lerobot.sim.scene import EE_HOME

    assert np.abs(first - EE_HOME).max() <= 0.03 + 2e-3 and np.abs(first - EE_HOME).max() > 2e-3
    starts.clear()
    run_goals(env, lambda g: DoNothing(), drawer_goals, episode_steps=2, on_episode=record)
    np.testing.assert_allclose(np.stack(starts), np.repeat(EE_HOME[None], 3, 0), atol=2e-3)  # default: home
