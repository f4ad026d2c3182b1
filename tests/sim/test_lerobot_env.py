"""`lerobot-eval --env.type=val_sawyer`: the goal-conditioned task env, its LeRobot config, a real run."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

from val_lerobot.constants import CAMERA, GOAL_IMAGE, GYM_GOAL_ENV_ID, OBS_IMAGE, OBS_STATE

REPO = Path(__file__).resolve().parents[2]


def test_goal_env_is_deterministic_per_seed_and_success_comes_from_the_predicate():
    from val_lerobot.sim.experts import make_expert

    env = gym.make(GYM_GOAL_ENV_ID, task="open_drawer")
    assert env.spec.max_episode_steps == 65
    obs, info = env.reset(seed=11)
    again, info2 = env.reset(seed=11)
    assert info["scene_seed"] == info2["scene_seed"] >= 1_000_000 and info["split"] == "heldout"
    assert np.array_equal(obs["pixels"]["goal"], again["pixels"]["goal"])
    assert env.reset(seed=12)[1]["scene_seed"] != info["scene_seed"]
    assert set(obs) == {"pixels", "agent_pos"} and set(obs["pixels"]) == {CAMERA, "goal"}
    assert not info["is_success"]
    # Doing nothing: the drawer stays shut, no success at the horizon.
    env.reset(seed=11)
    for _ in range(5):
        *_, info = env.step(np.zeros(4, np.float32))
    assert not info["is_success"]
    # The expert that made the goal, replayed from the same start: success (judged on the simulator state).
    raw = env.unwrapped
    env.reset(seed=11)
    expert = make_expert("open_drawer", raw.scene_env, seed=raw.expert_seed, park=False)
    expert.reset({}, {})
    truncated = False
    for _ in range(65):
        obs, _, terminated, truncated, info = env.step(expert.act(obs, info))
        if truncated:
            break
    assert truncated and info["is_success"]
    env.close()


def test_goal_env_passes_check_env_with_warnings_as_errors():
    from gymnasium.utils.env_checker import check_env

    env = gym.make(GYM_GOAL_ENV_ID, task="press_button")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


def test_lerobot_env_config_builds_lerobot_observations():
    from lerobot.envs.factory import make_env
    from lerobot.envs.utils import env_to_policy_features, preprocess_observation

    from val_lerobot.errors import UserError
    from val_lerobot.sim.lerobot_env import ValSawyerEnv

    cfg = ValSawyerEnv(task="lift_object", episode_length=4)
    assert cfg.type == "val_sawyer"
    features = env_to_policy_features(cfg)
    assert features[OBS_IMAGE].shape == features[GOAL_IMAGE].shape == (3, 48, 48)
    assert features[OBS_STATE].shape == (4,)
    envs = make_env(cfg, n_envs=1)
    vec = envs["val_sawyer"][0]
    try:
        assert vec.call("_max_episode_steps")[0] == 4
        obs, _ = vec.reset(seed=[3])
        batch = preprocess_observation(obs)
        assert batch[OBS_IMAGE].shape == batch[GOAL_IMAGE].shape == (1, 3, 48, 48)
        assert batch[GOAL_IMAGE].dtype == torch.float32 and float(batch[GOAL_IMAGE].max()) <= 1.0
        for _ in range(4):
            obs, _, _, _, info = vec.step(np.zeros((1, 4), np.float32))
        assert "final_info" in info and info["final_info"]["is_success"].tolist() == [False]
    finally:
        vec.close()
    with pytest.raises(UserError, match="env.task"):
        ValSawyerEnv(task="fly")


def _tiny_awac(folder: Path) -> Path:
    """A tiny val_awac policy with its tiny VQ-VAE, saved by save_pretrained (random weights)."""
    from val_lerobot.policies.awac.configuration_awac import AWACConfig
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    torch.manual_seed(0)
    VQVAEPolicy(VQVAEConfig(device="cpu", first_channels=8, hidden_channels=16, residual_channels=8)).save_pretrained(
        folder / "vqvae_run")
    policy = AWACPolicy(AWACConfig(device="cpu", policy_hidden=[16], q_hidden=[16], bf16=False,
                                   vqvae_path=str(folder / "vqvae_run")))
    policy.save_pretrained(folder / "model")
    return folder / "model"


def test_lerobot_eval_runs_a_copied_awac_policy_on_held_out_scenes(tmp_path):
    model = _tiny_awac(tmp_path / "run")
    for name in ("config.json", "model.safetensors", "policy_preprocessor.json", "policy_postprocessor.json"):
        assert (model / name).is_file(), name
    assert (model / "vqvae" / "model.safetensors").is_file()
    moved = tmp_path / "robot_pc" / "awac"
    shutil.copytree(model, moved)
    shutil.rmtree(tmp_path / "run")  # the run dir (and the VQ-VAE it was trained with) is gone
    cwd = tmp_path / "elsewhere"
    cwd.mkdir()
    from val_lerobot.testing.plugins import discovery_pythonpath

    path = [str(REPO), *discovery_pythonpath(tmp_path / "dists", REPO), os.environ.get("PYTHONPATH", "")]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in path if p), "OMP_NUM_THREADS": "1"}
    out = tmp_path / "eval_out"
    argv = [sys.executable, "-m", "lerobot.scripts.lerobot_eval", f"--policy.path={moved}", "--env.type=val_sawyer",
            "--env.task=open_drawer", "--env.episode_length=3", "--eval.n_episodes=2", "--eval.batch_size=2",
            f"--output_dir={out}"]
    r = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    info = json.loads((out / "eval_info.json").read_text())
    overall = info["overall"]
    assert overall["n_episodes"] == 2
    assert overall["pc_success"] == 0.0  # an untrained policy opens no drawer in 3 steps; the env judged it
    assert "discover_packages_path" not in " ".join(argv)
