"""Which scenes a recipe evaluates in: the practised ones, and other held-out scenes that afford its tasks."""

from __future__ import annotations

import pytest

from val_lerobot.envs import make_sim_env
from val_lerobot.errors import UserError
from val_lerobot.eval.goals import scene_tasks
from val_lerobot.recipes.phases.evaluate import check_evaluation_tasks, evaluation_scenes
from val_lerobot.recipes.registry import load_recipe


@pytest.fixture(scope="module")
def env():
    e = make_sim_env(48)
    yield e
    e.close()


def test_every_seed_of_the_quickstart_evaluates_its_tasks_in_another_scene(env):
    tasks = load_recipe(["recipe=quickstart"]).evaluate.tasks
    assert tasks
    for seed in range(4):  # seed 2's first candidate, 1502000, affords no open_drawer
        cfg = load_recipe(["recipe=quickstart", f"seed={seed}"])
        check_evaluation_tasks(cfg)  # no error
        scenes = evaluation_scenes(cfg, env)
        assert scenes["practised"] == [1_000_000] and len(scenes["other"]) == 1
        (other,) = scenes["other"]
        assert set(tasks) <= set(scene_tasks(env, other)), (seed, other)
    assert evaluation_scenes(load_recipe(["recipe=quickstart", "seed=2"]), env)["other"] != [1_502_000]
    assert "open_drawer" not in scene_tasks(env, 1_502_000)


def test_without_named_tasks_the_other_scenes_are_consecutive(env):
    cfg = load_recipe(["recipe=quickstart", "seed=2", "evaluate.tasks=[]", "evaluate.other_scenes=3"])
    assert evaluation_scenes(cfg, env)["other"] == [1_502_000, 1_502_001, 1_502_002]


def test_too_many_other_scenes_for_the_tasks_is_a_clear_error(env, monkeypatch):
    import val_lerobot.recipes.phases.evaluate as E

    monkeypatch.setattr(E, "OTHER_SCENE_TRIES", 3)
    cfg = load_recipe(["recipe=quickstart", "evaluate.other_scenes=4"])
    with pytest.raises(UserError, match=r"evaluate.other_scenes=4: only \d of the 3 held-out scenes from 1500000 afford"):
        evaluation_scenes(cfg, env)
