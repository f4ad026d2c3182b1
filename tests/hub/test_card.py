"""The dataset card: front matter like LeRobot's cards, and the right counts in the body."""

from __future__ import annotations

import pytest
import yaml

from val_lerobot.constants import ACTION, OBS_IMAGE, OBS_STATE, SCENE_SEED, SCENE_SPLIT
from val_lerobot.errors import UserError
from val_lerobot.datasets.card import render_card, seed_ranges, summarize_dataset


def test_card_renders_counts_tasks_scenes_features_and_citation(tiny_dataset, repo_id):
    summary = summarize_dataset(tiny_dataset, repo_id)
    card = render_card(summary, repo_id, license="cc-by-4.0", tags=["drawer"],
                       collection="Scripted play and one expert demo in the MuJoCo Sawyer scene.")
    front = yaml.safe_load(card.split("---\n", 2)[1])
    assert front == {
        "license": "cc-by-4.0",
        "task_categories": ["robotics"],
        "tags": ["LeRobot", "val_lerobot", "val_sim_sawyer", "drawer"],
        "configs": [{"config_name": "default", "data_files": "data/*/*.parquet"}],
    }
    body = card.split("---\n", 2)[2]
    for row in ("| Robot type | `val_sim_sawyer` |", "| Frames per second | 5 |", "| Episodes | 2 |",
                "| Frames | 11 |", "| Tasks | 2 |", "| License | cc-by-4.0 (chosen by the uploader) |",
                "| `play` | 1 | 6 |", "| `expert:open_drawer` | 1 | 5 |",
                "| train | 1 | 1 | 100 |", "| heldout | 1 | 1 | 9001 |",
                f"| `{OBS_IMAGE}` | image | (48, 48, 3) | height, width, channel |",
                f"| `{OBS_STATE}` | float32 | (4,) | ee_x, ee_y, ee_z, gripper |",
                f"| `{ACTION}` | float32 | (4,) | dx, dy, dz, gripper |",
                f"| `{SCENE_SEED}` | int64 | (1,) |  |", f"| `{SCENE_SPLIT}` | int64 | (1,) |  |"):
        assert row in body, row
    assert "Scripted play and one expert demo in the MuJoCo Sawyer scene." in body
    assert f'LeRobotDataset("{repo_id}")' in body and f"val-dataset pull repo_id={repo_id}" in body
    assert "Khazatsky, Alexander and Nair, Ashvin and Jing, Daniel and Levine, Sergey" in body
    assert "ICRA" in body


def test_card_without_scene_features_and_default_collection_text(tiny_dataset, repo_id):
    summary = summarize_dataset(tiny_dataset, repo_id)
    summary.scene_splits = []
    with pytest.raises(UserError, match="choose the dataset's licence: license=<Hub licence id>"):
        render_card(summary, repo_id)  # no silent default
    card = render_card(summary, repo_id, license="cc0-1.0")
    assert "## Scenes" not in card
    # The synthetic dataset records no collector: the card says it does not know which.
    assert "1 episode of scripted or teleoperated (the dataset does not record which) *play*" in card
    assert "Collected by: unknown." in card
    assert "1 expert demonstration of `open_drawer`" in card
    assert yaml.safe_load(card.split("---\n", 2)[1])["license"] == "cc0-1.0"
    assert "| License | cc0-1.0 (chosen by the uploader) |" in card


def test_card_states_layout_units_ground_truth_links_and_the_collector(tiny_dataset, repo_id):
    import json

    from val_lerobot.constants import OBS_ENV_STATE
    from val_lerobot.datasets.card import FeatureSummary

    card = render_card(summarize_dataset(tiny_dataset, repo_id), repo_id, license="apache-2.0")
    assert "x 0.05 m of end-effector motion per step" in card and "in metres (world frame)" in card
    assert "https://arxiv.org/abs/2106.00671" in card and "https://github.com/huggingface/lerobot" in card
    assert "ground truth**" not in card  # no environment-state feature, no warning
    for manifest, expected in (
        ({"tool": "val-collect", "options": {"policy": "play"}}, "Collected by | scripted (val-collect, policy play"),
        ({"tool": "val-record", "teleop": "val_spacemouse"}, "teleoperated (val-record, a person at the val_spacemouse"),
        ({"tool": "val-record", "teleop": "val_scripted"}, "scripted (val-record with the val_scripted teleoperator)"),
    ):
        name = "val_collect.json" if manifest["tool"] == "val-collect" else "val_record.json"
        for old in ("val_collect.json", "val_record.json"):
            (tiny_dataset / "meta" / old).unlink(missing_ok=True)
        (tiny_dataset / "meta" / name).write_text(json.dumps(manifest))
        summary = summarize_dataset(tiny_dataset, repo_id)
        summary.features.append(FeatureSummary(OBS_ENV_STATE, "float32", [30], None))
        card = render_card(summary, repo_id, license="apache-2.0")
        assert expected in card, expected
        assert "scripted or teleoperated" not in card
        # Written by val_lerobot's own tools: the T+1 frame layout is stated, and the ground-truth warning.
        assert "**T + 1 frames**" in card and "all-zero action that was never executed" in card
        assert f"**`{OBS_ENV_STATE}` is simulator ground truth**" in card


def test_seed_ranges_compress_consecutive_runs():
    assert seed_ranges([5, 1, 2, 3, 3, 9, 10, 12]) == [(1, 3), (5, 5), (9, 10), (12, 12)]
    assert seed_ranges([]) == []
