"""online.goal_source=expert: practice goals are the scripted experts' final frames (an oracle affordance model)."""

import gymnasium as gym
import numpy as np
import pytest
import torch

import val_lerobot.sim  # noqa: F401  registers the env id
from val_lerobot import constants as K
from val_lerobot.errors import ArgsError, UserError
from val_lerobot.eval.goals import make_goals
from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy
from val_lerobot.recipes.config import AffordConfig, OnlineConfig, RecipeConfig
from val_lerobot.recipes.phases.online import EXPERT_GOAL_SEED, check_practice_tasks, expert_goal_pool
from val_lerobot.recipes.run import Run
from val_lerobot.rl.agent import images_to_tensor
from val_lerobot.rl.latent_space import VQLatents

SCENE = 1_000_000  # affords open_drawer among others (scene v2)


def test_the_pool_is_the_experts_final_frames_of_every_task(tmp_path):
    torch.manual_seed(0)
    vq = VQVAEPolicy(VQVAEConfig(device="cpu", first_channels=8, hidden_channels=16, residual_channels=8)).eval()
    cfg = RecipeConfig(run_dir=tmp_path / "run", seed=2,
                       online=OnlineConfig(goal_source="expert", expert_goals_per_task=1, goal_pool=9))
    env = gym.make(K.GYM_ENV_ID, image_size=48)
    try:
        obs, info = env.reset(options={"scene_seed": SCENE})
        pool = expert_goal_pool(Run(cfg), env, VQLatents(vq), SCENE, images_to_tensor(obs[K.ENV_OBS_IMAGE])[None])
        goals = make_goals(env, [SCENE], 1, seed=EXPERT_GOAL_SEED + 2000, goal_frame=cfg.evaluate.goal_frame)
        evaluation = make_goals(env, [SCENE], 1, seed=cfg.seed, goal_frame=cfg.evaluate.goal_frame)
        cfg.online.expert_goal_tasks = ["open_drawer"]
        drawer = expert_goal_pool(Run(cfg), env, VQLatents(vq), SCENE, images_to_tensor(obs[K.ENV_OBS_IMAGE])[None])
    finally:
        env.close()
    assert {g.task for g in goals} == set(info["tasks"]) and "open_drawer" in info["tasks"]
    z = vq.encode(images_to_tensor(np.stack([g.image for g in goals])))
    assert pool.shape == (9, z.shape[1])
    assert torch.equal(pool, z[torch.arange(9) % len(z)])  # every task's goal, in turn
    # One task only: its goal, repeated.
    assert torch.equal(drawer, z[[g.task for g in goals].index("open_drawer")].expand(9, -1))
    # Other expert seeds than the evaluation's: where the expert is noisy (the drawer) the images differ.
    # (The lift_object expert is deterministic: its goal image is the evaluation's whatever the seed.)
    drawer_goal, drawer_eval = ([g.image for g in gs if g.task == "open_drawer"][0] for gs in (goals, evaluation))
    assert not np.array_equal(drawer_goal, drawer_eval)


def test_expert_goals_need_no_affordance_model_and_a_positive_count(tmp_path):
    RecipeConfig(run_dir=tmp_path, afford=AffordConfig(model="none"), online=OnlineConfig(goal_source="expert"))
    with pytest.raises(ArgsError, match="afford.model=none leaves online practice"):
        RecipeConfig(run_dir=tmp_path, afford=AffordConfig(model="none"))
    with pytest.raises(ArgsError, match="expert_goals_per_task"):
        OnlineConfig(expert_goals_per_task=0)


def test_unknown_practice_tasks_and_real_robots_are_refused_before_anything_runs(tmp_path):
    cfg = RecipeConfig(run_dir=tmp_path, online=OnlineConfig(goal_source="expert", scene_seeds=[SCENE],
                                                             expert_goal_tasks=["open_drawer", "open_drawr"]))
    with pytest.raises(UserError, match=r"open_drawr is possible in none of the online scenes \[1000000\]"):
        check_practice_tasks(cfg)
    cfg.online.expert_goal_tasks = ["open_drawer"]
    check_practice_tasks(cfg)
    cfg.env = "real"
    with pytest.raises(UserError, match="a real robot has none"):
        check_practice_tasks(cfg)
