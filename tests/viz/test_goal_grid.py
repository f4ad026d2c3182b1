"""The report's affordance_goals.png: a labelled grid, a row per scene (first frame, then K goals)."""

import numpy as np
import pytest


def test_goal_grid_has_a_row_per_scene_and_a_column_per_goal(tmp_path):
    from PIL import Image

    from val_lerobot.viz.goal_grid import goal_grid

    rng = np.random.default_rng(0)
    initial = rng.integers(0, 255, (3, 48, 48, 3), dtype=np.uint8)
    goals = rng.integers(0, 255, (3, 4, 48, 48, 3), dtype=np.uint8)
    path = goal_grid(initial, goals, [1000000, 1000001, 1000002], tmp_path / "g.png", title="imagined goals")
    w, h = Image.open(path).size
    assert w > h  # 5 columns by 3 rows, not one long column
    wide = goal_grid(initial[:1], goals[:1], [7], tmp_path / "one.png")
    w1, h1 = Image.open(wide).size
    assert w1 > 3 * h1 / 2 and h1 < h  # one scene: one row
    with pytest.raises(ValueError, match="scene seeds"):
        goal_grid(initial, goals, [1, 2], tmp_path / "bad.png")
