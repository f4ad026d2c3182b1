"""val-eval visibility: goal vs the same frame with the task undone, pixels and latent eps."""

import json

import numpy as np
import pytest

from val_lerobot.errors import UserError
from val_lerobot.eval.visibility import VisibilityConfig, changed_pixels, run_visibility, undone_pairs


def test_changed_pixels_counts_pixels_over_the_threshold_in_any_channel():
    a = np.zeros((4, 4, 3), np.uint8)
    b = a.copy()
    b[0, 0, 2] = 9  # over 8 in one channel
    b[1, 1] = 8  # not over
    b[2, 2, 0] = 200
    assert changed_pixels(a, b, 8) == 2
    assert changed_pixels(a, a, 8) == 0


def test_undo_puts_the_task_items_back_as_at_reset_and_leaves_the_arm():
    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.sim.state import IDX

    env = gym.make(GYM_ENV_ID, max_episode_steps=200)
    try:
        seed = next(s for s in range(1_000_000, 1_000_100) if "open_drawer" in env.reset(options={"scene_seed": s})[1]["tasks"])
        env.reset(options={"scene_seed": seed})
        opening0 = env.unwrapped.env_state()[IDX["handle_drawer_opening"]]
        [pair] = undone_pairs(env, "open_drawer", [seed])
        u = env.unwrapped
        assert abs(u.env_state()[IDX["handle_drawer_opening"]] - opening0) < 1e-9  # the drawer is back
        assert changed_pixels(pair.goal, pair.undone) >= 40  # a pulled-out drawer is plain to see at 48x48
    finally:
        env.close()


def test_visibility_writes_the_report_and_the_grid(tmp_path):
    cfg = VisibilityConfig(out_dir=str(tmp_path), scenes=2, tasks=["press_button", "lift_object"], grid_scenes=1)
    report = run_visibility(cfg)
    saved = json.loads((tmp_path / "visibility.json").read_text())
    assert saved["tasks"].keys() == report["tasks"].keys() == {"press_button", "lift_object"}
    for task, t in saved["tasks"].items():
        assert t["scenes"] == 2 and len(t["rows"]) == 2
        assert t["pixels_changed"]["median"] >= 20, (task, t["pixels_changed"])  # latched cap + drawer; lifted object
        assert "latent_contrast_eps" not in t
    assert (tmp_path / "visibility_grid.png").stat().st_size > 1000


def test_latent_contrast_in_units_of_a_given_eps(tmp_path):
    from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    vq = VQVAEPolicy(VQVAEConfig(device="cpu", first_channels=8, hidden_channels=16, residual_channels=8)).eval()
    vq.save_pretrained(tmp_path / "vq")
    report = run_visibility(VisibilityConfig(out_dir=str(tmp_path / "out"), scenes=1, tasks=["press_button"],
                                             vqvae=str(tmp_path / "vq"), eps=1e-3))
    t = report["tasks"]["press_button"]
    assert t["latent_contrast_eps"]["median"] >= 0 and 0.0 <= t["fraction_at_least_target"] <= 1.0
    assert t["rows"][0]["latent_contrast_eps"] == pytest.approx(t["latent_contrast_eps"]["median"])
    assert report["eps"]["eps"] == 1e-3


def test_a_vqvae_without_a_prior_or_eps_is_refused():
    with pytest.raises(UserError, match="prior="):
        VisibilityConfig(vqvae="some/model")
    with pytest.raises(UserError, match="unknown task"):
        VisibilityConfig(tasks=["fly"])
