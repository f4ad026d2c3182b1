"""Affordance metrics: precision/coverage arithmetic, reference samplers, NLL, grids, outcomes."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from val_lerobot.errors import UserError
from val_lerobot.eval.affordance import (
    SceneOutcomes,
    affordance_grid,
    collect_scene_outcomes,
    evaluate_affordances,
    initial_frame_sampler,
    latent_scale,
    marginal_sampler,
    nll_bits_per_code,
    other_scenes_sampler,
    precision_coverage,
    reconstruction_mse,
)
from val_lerobot.policies.pixelcnn.configuration_pixelcnn import PixelCNNConfig
from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy
from val_lerobot.testing.model_fixtures import blob_images


def _vqvae() -> VQVAEPolicy:
    # Untrained: its latents of scene-v2 frames are tiny; with seed 2 (unlike 0) they still tell held-out scenes apart.
    torch.manual_seed(2)
    return VQVAEPolicy(VQVAEConfig(device="cpu", first_channels=16, hidden_channels=32, residual_channels=16)).eval()


def test_precision_and_coverage_count_hits_within_eps():
    outcomes = {"open": torch.tensor([[0.0, 0.0]]), "press": torch.tensor([[10.0, 0.0], [10.0, 5.0]])}
    samples = torch.tensor([[0.5, 0.0], [10.0, 4.0], [50.0, 50.0], [3.0, 0.0]])
    r = precision_coverage(samples, outcomes, eps=1.0)
    assert r["precision"] == pytest.approx(0.5) and r["coverage"] == 1.0 and r["tasks_hit"] == ["open", "press"]
    # nearest outcome per sample: 0.5, 1, ~52, 3; torch's median of an even count is the lower middle
    assert r["nearest"] == pytest.approx(1.0)
    r = precision_coverage(samples[:1], outcomes, eps=1.0)
    assert r["precision"] == 1.0 and r["coverage"] == 0.5 and r["tasks_hit"] == ["open"]
    assert math.isnan(precision_coverage(samples, {}, eps=1.0)["precision"])


def test_each_outcome_can_have_its_own_hit_radius():
    outcomes = {"open": torch.tensor([[0.0, 0.0]]), "press": torch.tensor([[10.0, 0.0]])}
    samples = torch.tensor([[0.5, 0.0], [8.0, 0.0]])
    # at one eps of 1 only the first sample hits; with radii 1 (open) and 3 (press) both do
    assert precision_coverage(samples, outcomes, eps=1.0)["precision"] == 0.5
    r = precision_coverage(samples, outcomes, eps=1.0, radii={"open": torch.tensor([1.0]), "press": torch.tensor([3.0])})
    assert r["precision"] == 1.0 and r["tasks_hit"] == ["open", "press"]
    r = precision_coverage(samples, outcomes, eps=99.0, radii={"open": torch.tensor([0.1]), "press": torch.tensor([0.1])})
    assert r["precision"] == 0.0 and r["coverage"] == 0.0  # the radii replace eps, not add to it


def test_with_radii_from_the_first_frame_the_first_frame_never_hits():
    vq = _vqvae()
    x0, outcome = (blob_images(2, size=48, seed=3) * 255).round().byte().permute(0, 2, 3, 1).numpy()
    scene = SceneOutcomes(1_000_000, x0, {"open_drawer": outcome[None]})
    z_outcome = vq.encode(torch.from_numpy(outcome[None]).movedim(-1, -3).float() / 255)
    samplers = {"start": initial_frame_sampler(vq), "outcome": lambda x, k, seed: z_outcome.repeat(k, 1)}
    rep = evaluate_affordances([scene], samplers, vq, k=4, eps=1e9, outcome_radius=0.5)
    assert rep["outcome_radius"] == 0.5
    assert rep["models"]["start"]["precision"] == 0.0 and rep["models"]["outcome"]["precision"] == 1.0
    assert evaluate_affordances([scene], samplers, vq, k=4, eps=1e9)["models"]["start"]["precision"] == 1.0


def test_reference_samplers():
    vq = _vqvae()
    codes = torch.full((5, 12, 12), 7)
    codes[:, 0, 0] = 3
    z = marginal_sampler(vq, codes)(torch.zeros(2, 3, 48, 48), 4, 0)
    expected = codes[:1].expand(8, -1, -1)
    assert z.shape == (8, 720) and torch.equal(z, vq.indices_to_latent(expected))
    x0 = blob_images(2, seed=1)
    z = initial_frame_sampler(vq)(x0, 3, 0)
    assert z.shape == (6, 720) and torch.equal(z[3:], vq.encode(x0[1:]).expand(3, -1))
    pool = {1: torch.zeros(3, 720), 2: torch.ones(3, 720), 3: 2 * torch.ones(3, 720)}
    z = other_scenes_sampler(pool, [1, 2])(torch.zeros(2, 3, 48, 48), 50, 0)
    assert z.shape == (100, 720)
    assert (z[:50, 0] != 0).all() and (z[50:, 0] != 1).all()  # never the scene's own frames


def test_evaluate_affordances_perfect_and_useless_samplers():
    vq = _vqvae()
    imgs = (blob_images(6, seed=2) * 255).round().to(torch.uint8).permute(0, 2, 3, 1).numpy()
    scenes = [
        SceneOutcomes(1, imgs[0], {"open": imgs[1:2], "press": imgs[2:3]}),
        SceneOutcomes(2, imgs[3], {"lift": imgs[4:6]}),
    ]
    targets = [vq.encode(torch.from_numpy(imgs[[1, 2]]).permute(0, 3, 1, 2).float() / 255),
               vq.encode(torch.from_numpy(imgs[[4, 5]]).permute(0, 3, 1, 2).float() / 255)]

    def perfect(x0, k, seed):
        return torch.cat([t.repeat(k // 2, 1) for t in targets])

    def useless(x0, k, seed):
        return torch.full((x0.shape[0] * k, 720), 1e3)

    rep = evaluate_affordances(scenes, {"perfect": perfect, "useless": useless}, vq, k=4, eps=1e-3)
    assert rep["models"]["perfect"]["precision"] == 1.0 and rep["models"]["perfect"]["coverage"] == 1.0
    assert rep["models"]["useless"]["precision"] == 0.0 and rep["models"]["useless"]["coverage"] == 0.0
    assert [r["scene_seed"] for r in rep["models"]["perfect"]["per_scene"]] == [1, 2]
    assert rep["models"]["perfect"]["nearest"] == pytest.approx(0.0, abs=1e-3)
    useless_nearest = rep["models"]["useless"]["nearest"]
    assert useless_nearest > 1e4 and rep["models"]["useless"]["nearest_eps"] == pytest.approx(useless_nearest / 1e-3)
    scale = latent_scale(scenes, vq)
    within = float(torch.dist(targets[0][0], targets[0][1]))  # scene 1's two outcomes (scene 2's: one task, two frames)
    within2 = float(torch.dist(targets[1][0], targets[1][1]))
    # torch.median of two values is the lower one
    assert scale["median_distance_within_scene"] == pytest.approx(min(within, within2), rel=1e-4)
    assert scale["median_distance_across_scenes"] > 0


def test_nll_of_a_uniform_model_is_log2_of_the_codebook():
    p = PixelCNNPolicy(PixelCNNConfig(device="cpu", channels=16, num_layers=2, head_channels=16))
    torch.nn.init.zeros_(p.model.head[2].weight)
    torch.nn.init.zeros_(p.model.head[2].bias)
    c = torch.randint(0, 512, (3, 12, 12))
    assert nll_bits_per_code(p, c, c) == pytest.approx(9.0, abs=1e-5)


def test_reconstruction_mse_and_grid(tmp_path):
    from PIL import Image

    vq = _vqvae()
    imgs = (blob_images(3) * 255).round().to(torch.uint8).permute(0, 2, 3, 1).numpy()
    mse = reconstruction_mse(vq, imgs)
    manual = float(((vq.reconstruct(torch.from_numpy(imgs).permute(0, 3, 1, 2).float() / 255)
                     - torch.from_numpy(imgs).permute(0, 3, 1, 2).float() / 255) ** 2).mean())
    assert mse == pytest.approx(manual, rel=1e-5)
    blocks = {"a": np.stack([imgs[:2]] * 3), "b": np.stack([imgs[:1]] * 3)}
    path = affordance_grid(imgs, blocks, tmp_path / "grid.png", pad=2, scale=1)
    w, h = Image.open(path).size
    assert w == 3 * 50 + 2 and h == 4 * 50 + 2 * 3 * 2 + 2
    assert not list(tmp_path.glob("*.tmp.png"))


def test_expert_outcomes_of_a_heldout_scene():
    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401  registers the env
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.sim.splits import HELDOUT_SEEDS

    env = gym.make(GYM_ENV_ID, max_episode_steps=200)
    try:
        seed = HELDOUT_SEEDS.start + 3
        (scene,) = collect_scene_outcomes(env, [seed])
        _, info = env.reset(options={"scene_seed": seed})
    finally:
        env.close()
    assert scene.scene_seed == seed and scene.initial_image.shape == (48, 48, 3)
    assert scene.outcomes and set(scene.outcomes) <= set(info["tasks"])
    for frames in scene.outcomes.values():
        assert frames.shape[1:] == (48, 48, 3) and frames.dtype == np.uint8
        assert not np.array_equal(frames[0], scene.initial_image)  # the task changed the scene


def test_expert_outcomes_with_the_hand_at_the_object_are_the_evaluation_goal_frames():
    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401  registers the env
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.eval.goals import make_goals
    from val_lerobot.sim.splits import HELDOUT_SEEDS

    env = gym.make(GYM_ENV_ID, max_episode_steps=200)
    try:
        seed = HELDOUT_SEEDS.start + 3
        (home,) = collect_scene_outcomes(env, [seed])
        (at_object,) = collect_scene_outcomes(env, [seed], goal_frame="at_object")
        goals = {g.task: g.image for g in make_goals(env, [seed], 1, goal_frame="at_object")}
        with pytest.raises(UserError, match="goal_frame='parked'; expected one of: at_object, home"):
            collect_scene_outcomes(env, [seed], goal_frame="parked")
    finally:
        env.close()
    assert set(at_object.outcomes) == set(home.outcomes) == set(goals)
    for task, frames in at_object.outcomes.items():
        assert np.array_equal(frames[0], goals[task])  # the same expert run as val-eval's first goal
        if task != "lift_object":  # lift_object keeps holding the object up in both
            assert not np.array_equal(frames[0], home.outcomes[task][0]), task  # the hand is elsewhere


def test_one_command_writes_the_report_and_grids(tmp_path, capsys):
    import json

    from val_lerobot.cli.eval_affordance import main
    from val_lerobot.policies.ccvae.configuration_ccvae import CCVAEConfig
    from val_lerobot.policies.ccvae.modeling_ccvae import CCVAEPolicy

    vq = _vqvae()
    vq.save_pretrained(tmp_path / "vq")
    pc = PixelCNNPolicy(PixelCNNConfig(device="cpu", vqvae_path=str(tmp_path / "vq"), channels=16, num_layers=2,
                                       head_channels=16))
    pc.save_pretrained(tmp_path / "pc")
    CCVAEPolicy(CCVAEConfig(device="cpu", channels=(8, 8, 8))).save_pretrained(tmp_path / "cc")
    rc = main([f"vqvae={tmp_path / 'vq'}", f"pixelcnn={tmp_path / 'pc'}", f"ccvae={tmp_path / 'cc'}",
               f"out_dir={tmp_path / 'out'}", "heldout_scenes=2", "train_scenes=1", "k=4", "show=2", "scene_frames=1"])
    assert rc == 0
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert set(report["affordance"]["models"]) == {"val_pixelcnn", "ccrig_ccvae", "ref_initial_frame",
                                                   "ref_noisy_initial_frame", "ref_marginal_codes", "ref_other_scenes"}
    for m in report["affordance"]["models"].values():
        assert 0 <= m["precision"] <= 1 and 0 <= m["coverage"] <= 1 and len(m["per_scene"]) >= 1
        assert m["nearest_eps"] == pytest.approx(m["nearest"] / report["affordance"]["eps"])
    judged = report["affordance_scene_frames"]
    assert set(judged["models"]) == set(report["affordance"]["models"]) | {"ref_scene_frames"}
    assert judged["scenes"] == report["affordance"]["scenes"] and min(judged["pool_frames"]) > 50
    first = judged["models"]["ref_initial_frame"]  # every pool episode starts at the first frame: real, shows nothing
    assert first["real"] == 1.0 and first["precision"] == 0.0 and first["coverage"] == 0.0
    assert report["vqvae"]["recon_mse_heldout_scenes_heldout_objects"] > 0
    assert report["latent_scale"]["median_distance_across_scenes"] > 0
    assert report["pixelcnn"]["test_nll_bits_per_code"] > 0
    assert (tmp_path / "out" / "affordance_grid.png").is_file() and (tmp_path / "out" / "reconstruction_grid.png").is_file()
    out = capsys.readouterr().out
    assert "precision" in out and "judged by each scene's own frames" in out and "ref_scene_frames" in out
    assert main([f"vqvae={tmp_path / 'nothing'}", f"out_dir={tmp_path / 'o2'}"]) == 2  # clear error, exit 2
    assert main([f"vqvae={tmp_path / 'vq'}", "scene_frames=-1", f"out_dir={tmp_path / 'o3'}"]) == 2
    assert "scene_frames must be >= 0" in capsys.readouterr().err
