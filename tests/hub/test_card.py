"""The dataset card: front matter like LeRobot's cards, and the right counts in the body."""

from __future__ import annotations

import yaml

from val_lerobot.constants import ACTION, OBS_IMAGE, OBS_STATE, SCENE_SEED, SCENE_SPLIT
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
                "| Frames | 11 |", "| Tasks | 2 |", "| License | cc-by-4.0 |",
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
    card = render_card(summary, repo_id)
    assert "## Scenes" not in card
    assert "1 episode of scripted or teleoperated *play*" in card
    assert "1 expert demonstration of `open_drawer`" in card
    assert yaml.safe_load(card.split("---\n", 2)[1])["license"] == "apache-2.0"


def test_seed_ranges_compress_consecutive_runs():
    assert seed_ranges([5, 1, 2, 3, 3, 9, 10, 12]) == [(1, 3), (5, 5), (9, 10), (12, 12)]
    assert seed_ranges([]) == []
