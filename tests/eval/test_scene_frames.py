"""The scene-frame judge: goals matched to the scene's own real frames, labelled by the simulator."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from val_lerobot.eval.affordance import noisy_initial_frame_sampler
from val_lerobot.eval.scene_frames import collect_scene_pools, judge_goals, real_frames_sampler
from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy
from val_lerobot.testing.model_fixtures import blob_images


def test_a_goal_shows_a_task_only_when_it_is_real_and_its_nearest_frame_shows_it():
    pool = torch.tensor([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [10.0, 10.0]])
    shows = np.array([[False, False], [True, False], [False, True], [True, True]])
    samples = torch.tensor([
        [0.1, 0.0],    # real, nearest frame 0: shows nothing
        [10.0, 0.4],   # real, nearest frame 1: shows task 0
        [5.0, 20.0],   # nearest frame 2 or 3, 10 away: not real, shows nothing
        [10.0, 1.1],   # nearest frame 1 but 1.1 away: not real at eps 1
    ])
    scores, nearest = judge_goals(samples, pool, shows, eps=1.0)
    assert scores["real"] == 0.5 and scores["precision"] == 0.25
    assert scores["coverage"] == 0.5 and scores["tasks_shown"] == [0]
    assert nearest[:2].tolist() == pytest.approx([0.1, 0.4]) and nearest[3] == pytest.approx(1.1)
    scores, _ = judge_goals(samples, pool, shows, eps=100.0)  # everything real: frame 2 or 3 shows task 1
    assert scores["coverage"] == 1.0 and scores["real"] == 1.0


def test_the_noisy_first_frame_keeps_most_codes_of_its_own_scene():
    torch.manual_seed(0)
    vq = VQVAEPolicy(VQVAEConfig(device="cpu", first_channels=16, hidden_channels=32, residual_channels=16)).eval()
    x0 = blob_images(2, seed=3)
    with torch.no_grad():
        clean = noisy_initial_frame_sampler(vq, fraction=0.0)(x0, 3, 0)
        noisy = noisy_initial_frame_sampler(vq, fraction=0.2)(x0, 3, 0)
        assert torch.equal(clean, vq.encode(x0).repeat_interleave(3, dim=0))
        grid = vq.encode_indices(x0).shape[-1]
        changed = ~torch.isclose(noisy.view(6, -1, grid * grid), clean.view(6, -1, grid * grid)).all(dim=1)
    assert 0.1 < changed.float().mean() < 0.3  # about a fifth of the positions (a code drawn as itself stays)


def test_a_heldout_scenes_pool_labels_its_frames_with_the_tasks_effects():
    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401  registers the env
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.sim.splits import HELDOUT_SEEDS

    env = gym.make(GYM_ENV_ID, max_episode_steps=200)
    try:
        seed = HELDOUT_SEEDS.start + 3
        (pool,) = collect_scene_pools(env, [seed], play_episodes=1, experts_per_task=1)
        _, info = env.reset(options={"scene_seed": seed})
        torch.manual_seed(0)
        vq = VQVAEPolicy(VQVAEConfig(device="cpu", first_channels=16, hidden_channels=32, residual_channels=16)).eval()
        sample = real_frames_sampler(env, [pool], vq, episodes=1)
        with pytest.raises(ValueError, match="play_episodes must be >= 1"):
            collect_scene_pools(env, [seed], play_episodes=0)
    finally:
        env.close()
    assert pool.tasks == list(info["tasks"]) and len(pool.tasks) >= 3
    assert pool.frames.dtype == np.uint8 and pool.frames.shape[1:] == (48, 48, 3)
    assert pool.shows.shape == (len(pool.frames), len(pool.tasks))
    assert np.array_equal(pool.frames[0], pool.initial_image) and not pool.shows[0].any()  # the start shows nothing
    assert pool.shows.any(axis=0).all()  # each task's expert shows its effect somewhere
    with torch.no_grad():
        z = sample(torch.zeros(1, 3, 48, 48), 5, 0)
    assert z.shape == (5, vq.config.latent_dim)
