"""Effect probes: labels from the simulator's state, the balanced fit, the held-out check, the scores."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from val_lerobot.errors import UserError
from val_lerobot.eval.effects import (
    EffectProbe,
    effect_labels,
    effect_scores,
    evaluate_effects,
    fit_effect_probe,
    probe_from_prior,
    rates,
    validate_probe,
)
from val_lerobot.sim.state import IDX, ENV_STATE_NAMES

TASKS = ["open_drawer", "press_button", "lift_object"]


def _state(**entries) -> np.ndarray:
    s = np.zeros(len(ENV_STATE_NAMES), dtype=np.float32)
    for k, v in entries.items():
        s[IDX[k]] = v
    return s


def test_labels_are_the_tasks_effects_on_the_state():
    closed = _state(handle_drawer_present=1, handle_drawer_opening=0.0, object_present=1, object_z=0.0)
    opened = _state(handle_drawer_present=1, handle_drawer_opening=0.1, object_present=1, object_z=0.0)
    lifted = _state(handle_drawer_present=1, object_present=1, object_z=0.1)
    pressed = _state(button_present=1, button_pressed=1)
    no_drawer = _state(handle_drawer_present=0, handle_drawer_opening=0.1)  # an absent drawer is never open
    labels = effect_labels(np.stack([closed, opened, lifted, pressed, no_drawer]), TASKS)
    assert labels.tolist() == [[False, False, False], [True, False, False], [False, False, True],
                               [False, True, False], [False, False, False]]
    assert effect_labels(np.zeros((0, len(ENV_STATE_NAMES))), TASKS).shape == (0, 3)


def _separable(n: int = 400, seed: int = 0):
    """Latents where dimension 0 carries task 0's label and dimension 1 task 1's (rare: 5%); task 2 never
    happens."""
    g = torch.Generator().manual_seed(seed)
    y = torch.stack([torch.rand(n, generator=g) < 0.5, torch.rand(n, generator=g) < 0.05,
                     torch.zeros(n, dtype=torch.bool)], dim=1)
    z = torch.randn(n, 8, generator=g)
    z[:, 0] += 3 * y[:, 0].float()
    z[:, 1] += 3 * y[:, 1].float()
    return z, y


def test_the_balanced_fit_reads_a_rare_effect_and_never_fires_without_positives():
    z, y = _separable()
    probe = fit_effect_probe(z, y.numpy(), TASKS)
    assert probe.positives == [int(y[:, 0].sum()), int(y[:, 1].sum()), 0] and probe.frames == 400
    zt, yt = _separable(seed=1)
    shown = probe.shows(zt)
    for t in (0, 1):  # true positive rate high, false positive rate low, the rare task included
        assert shown[yt[:, t], t].float().mean() > 0.85, t
        assert shown[~yt[:, t], t].float().mean() < 0.15, t
    assert not shown[:, 2].any()  # no training positive: never "shows" the effect
    r = rates(probe, zt, yt.numpy())
    assert r["open_drawer"]["tpr"] == pytest.approx(float(shown[yt[:, 0], 0].float().mean()))
    assert r["press_button"]["fpr"] == pytest.approx(float(shown[~yt[:, 1], 1].float().mean()))
    assert math.isnan(r["lift_object"]["tpr"]) and r["lift_object"]["fpr"] == 0.0


def _probe() -> EffectProbe:
    """Task t is shown exactly when z[t] > 0."""
    return EffectProbe(TASKS, torch.zeros(3), torch.ones(3), torch.eye(3) * 10, torch.zeros(3), [1, 1, 1], 3)


def test_validation_counts_outcomes_read_as_done_and_first_frames_read_as_done():
    probe = _probe()
    initial = torch.tensor([[-1.0, -1, -1], [1.0, -1, -1]])  # scene 1's first frame wrongly "shows" the drawer open
    outcomes = [{"open_drawer": torch.tensor([[1.0, -1, -1], [-1.0, -1, -1]])},
                {"open_drawer": torch.tensor([[1.0, -1, -1]]), "press_button": torch.tensor([[-1.0, 1, -1]])}]
    check = validate_probe(probe, initial, outcomes)
    # scene 0's second outcome sits on its own first frame; scene 1's open-drawer outcome is scene 1's first frame
    assert check["open_drawer"] == {"outcomes": 3, "tpr": pytest.approx(2 / 3), "scenes": 2, "fpr": 0.5,
                                    "train_positives": 1, "outcomes_in_own_scene": pytest.approx(2 / 3)}
    assert check["press_button"]["tpr"] == 1.0 and check["press_button"]["fpr"] == 0.0
    assert check["lift_object"]["outcomes"] == 0 and math.isnan(check["lift_object"]["tpr"])


def test_scores_count_afforded_effects_of_the_own_scene_only():
    probe = _probe()
    samples = torch.tensor([[1.0, -1, -1], [1.0, -1, 1], [-1.0, -1, -1], [-1.0, -1, 1]])
    s = effect_scores(probe, samples, ["open_drawer", "press_button"])
    # lift shown by two samples, but this scene does not afford it: it counts for nothing
    assert s == {"precision": 0.5, "coverage": 0.5, "tasks_shown": ["open_drawer"], "in_scene": 1.0}
    elsewhere = effect_scores(probe, samples, ["open_drawer"], in_scene=torch.tensor([False, True, True, True]))
    assert elsewhere["precision"] == 0.25 and elsewhere["in_scene"] == 0.75  # the first drawer goal is of another scene
    assert math.isnan(effect_scores(probe, samples, [])["coverage"])
    # two scenes, first frames far apart on a 4th dimension; scene 1's goals all lie nearer scene 0's first frame
    initial = torch.tensor([[0.0, 0, 0, 10], [0.0, 0, 0, -10]])
    goals = torch.cat([torch.nn.functional.pad(samples, (0, 1), value=9.0), torch.tensor([[1.0, 1, -1, 9]] * 4)])
    probe4 = EffectProbe(TASKS, torch.zeros(4), torch.ones(4), torch.cat([torch.eye(3) * 10, torch.zeros(1, 3)]),
                         torch.zeros(3), [1, 1, 1], 3)
    report = evaluate_effects(probe4, {"m": goals}, [["open_drawer", "press_button"], ["open_drawer"]], [10, 11],
                              initial)["m"]
    assert report["in_scene"] == 0.5 and report["coverage"] == pytest.approx(0.25) and report["precision"] == pytest.approx(0.25)
    assert report["coverage_any_scene"] == pytest.approx(0.75) and report["precision_any_scene"] == pytest.approx(0.75)
    assert report["coverage_by_task"] == {"open_drawer": 0.5, "press_button": 0.0}
    assert [r["scene_seed"] for r in report["per_scene"]] == [10, 11]


def test_a_prior_without_the_simulators_state_is_refused(tmp_path):
    from val_lerobot.testing.model_fixtures import write_tiny_dataset

    root = write_tiny_dataset(tmp_path / "tiny", episodes=1, frames=3)
    with pytest.raises(UserError, match="has no environment state; the effect probes are labelled from the simulator"):
        probe_from_prior(root, None, TASKS)


def test_the_affordance_command_scores_effects_with_probes_fit_on_a_simulated_prior(tmp_path):
    import json

    from val_lerobot.cli.eval_affordance import main
    from val_lerobot.policies.pixelcnn.configuration_pixelcnn import PixelCNNConfig
    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
    from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy
    from val_lerobot.sim.tasks import TASK_NAMES
    from val_lerobot.testing.datasets import run_cli

    prior = tmp_path / "prior"
    done = run_cli(["num_episodes=2", "max_steps=30", "workers=1", f"root={prior}", "repo_id=local/prior"])
    assert done.returncode == 0, done.stderr[-2000:]
    torch.manual_seed(2)
    VQVAEPolicy(VQVAEConfig(device="cpu", first_channels=16, hidden_channels=32, residual_channels=16)).save_pretrained(tmp_path / "vq")
    PixelCNNPolicy(PixelCNNConfig(device="cpu", vqvae_path=str(tmp_path / "vq"), channels=16, num_layers=2,
                                  head_channels=16)).save_pretrained(tmp_path / "pc")
    args = [f"vqvae={tmp_path / 'vq'}", f"pixelcnn={tmp_path / 'pc'}", f"out_dir={tmp_path / 'out'}", "heldout_scenes=2",
            "train_scenes=1", "k=4", "show=2", f"prior={prior}", "probe_frames=100"]
    assert main(args) == 0
    effects = json.loads((tmp_path / "out" / "report.json").read_text())["affordance_effects"]
    total = json.loads((prior / "meta" / "info.json").read_text())["total_frames"]
    assert effects["probe_frames"] == min(100, total) and effects["prior"] == str(prior)
    assert set(effects["probe"]) == set(TASK_NAMES)
    assert set(effects["models"]) == {"val_pixelcnn", "ref_initial_frame", "ref_marginal_codes", "ref_other_scenes"}
    for m in effects["models"].values():
        assert 0 <= m["coverage"] <= 1 and 0 <= m["precision"] <= 1 and len(m["per_scene"]) >= 1
    assert main([*args[:-2], f"prior={tmp_path / 'nowhere'}"]) == 2  # a clear error, exit 2
