"""Scripted experts: each succeeds where its task is possible, finishes early and holds still."""

import numpy as np
import pytest

from val_lerobot.errors import ArgsError, UserError
from val_lerobot.sim.experts import EXPERT_EPISODE_STEPS, EXPERTS, expert_goal, make_expert, run_expert
from val_lerobot.sim.tasks import TASK_NAMES, TASKS

SCENES_PER_TASK = 4
FIRST_SEED = 500
"""Scan from here (the benchmark starts at 0, so the tests look at other scenes)."""


@pytest.fixture(scope="module")
def scenes_by_task(blind_env):
    """The first SCENES_PER_TASK training seeds from FIRST_SEED where each task is possible."""
    found = {t: [] for t in TASK_NAMES}
    seed = FIRST_SEED
    while any(len(v) < SCENES_PER_TASK for v in found.values()):
        _, info = blind_env.reset(options={"scene_seed": seed})
        for t in info["tasks"]:
            if len(found[t]) < SCENES_PER_TASK:
                found[t].append(seed)
        seed += 1
        assert seed < FIRST_SEED + 1000, f"too few scenes afford some task: {found}"
    return found


def test_every_task_has_an_expert():
    assert sorted(EXPERTS) == sorted(TASK_NAMES)


@pytest.mark.parametrize("task", TASK_NAMES)
def test_expert_succeeds_and_holds_still(blind_env, scenes_by_task, task):
    for seed in scenes_by_task[task]:
        run = run_expert(blind_env, task, seed, seed=seed)
        final = run.episode.env_states[-1]
        assert TASKS[task].success(final, final), f"{task} failed in scene {seed}"
        assert run.success
        assert run.episode.num_steps == EXPERT_EPISODE_STEPS
        assert run.steps_to_finish is not None and run.steps_to_finish <= 65, (task, seed, run.steps_to_finish)
        # after the script, the arm does not move: the last frame is a clean goal image
        ee = run.episode.states[run.steps_to_finish + 2 :, :3]
        assert np.abs(ee - ee[-1]).max() < 2e-3, (task, seed)
        # the task was not already achieved at the start (it was possible, i.e. still to do)
        assert not TASKS[task].success(final, run.episode.env_states[0])
        if task != "lift_object":  # the others end with the open hand back at the reset pose
            np.testing.assert_allclose(run.episode.states[-1], run.episode.states[0], atol=0.02)


def test_expert_is_deterministic_under_a_seed(blind_env, scenes_by_task):
    seed = scenes_by_task["place_in_box"][0]
    a = run_expert(blind_env, "place_in_box", seed, seed=7, noise=0.1)
    b = run_expert(blind_env, "place_in_box", seed, seed=7, noise=0.1)
    c = run_expert(blind_env, "place_in_box", seed, seed=8, noise=0.1)
    np.testing.assert_array_equal(a.episode.actions, b.episode.actions)
    np.testing.assert_array_equal(a.episode.env_states, b.episode.env_states)
    assert not np.array_equal(a.episode.actions, c.episode.actions)


def test_expert_goal_gives_the_last_frame_and_state(env, scenes_by_task):
    seed = scenes_by_task["open_drawer"][0]
    image, state, success = expert_goal(env, "open_drawer", seed, seed=0)
    assert success
    assert image.dtype == np.uint8 and image.shape == (48, 48, 3)
    assert TASKS["open_drawer"].success(state, state)
    # the frame is the env's current (final) camera image, and it differs from the scene's start
    np.testing.assert_array_equal(image, env.render())
    obs, _ = env.reset(options={"scene_seed": seed})
    assert np.abs(obs["image"].astype(int) - image.astype(int)).sum() > 0


def test_park_override_leaves_the_hand_at_the_object(blind_env, scenes_by_task):
    seed = scenes_by_task["open_drawer"][0]
    parked = run_expert(blind_env, "open_drawer", seed, seed=0)
    left = run_expert(blind_env, "open_drawer", seed, seed=0, park=False)
    assert parked.success and left.success
    home = parked.episode.states[0, :3]
    np.testing.assert_allclose(parked.episode.states[-1, :3], home, atol=0.02)
    assert np.linalg.norm(left.episode.states[-1, :3] - home) > 0.05  # still by the drawer's handle
    # the task itself is carried out the same way: same actions until the park begins
    n = left.steps_to_finish
    np.testing.assert_array_equal(left.episode.actions[:n], parked.episode.actions[:n])
    assert make_expert("lift_object", blind_env, park=True).park and not make_expert("lift_object", blind_env).park


def test_expert_refuses_a_task_the_scene_does_not_afford(blind_env, scenes_by_task):
    seed = next(s for s in range(FIRST_SEED, FIRST_SEED + 1000)
                if "close_drawer" not in blind_env.reset(options={"scene_seed": s})[1]["tasks"])
    with pytest.raises(UserError, match="close_drawer.*not possible"):
        run_expert(blind_env, "close_drawer", seed)


def test_unknown_task_is_a_clear_error(blind_env):
    with pytest.raises(ArgsError, match="open_drawer"):
        make_expert("open_the_fridge", blind_env, 0)


def test_act_before_reset_is_an_error(blind_env):
    with pytest.raises(RuntimeError, match="reset"):
        make_expert("lift_object", blind_env, 0).act({}, {})
