"""Goal images: an episode's last camera frame as PNG plus its state, for goal-conditioned evaluation."""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from val_lerobot.datasets.writer import write_bytes_atomic

GOALS_DIR = "goals"
"""Sub-folder of the dataset holding goal images (LeRobot's loader ignores it)."""


def save_goal(root: Path, episode_index: int, images: dict[str, np.ndarray], record: dict[str, Any]) -> list[Path]:
    """Write goals/episode_<i>.<camera>.png per camera and goals/episode_<i>.json; returns the paths."""
    from PIL import Image

    folder = Path(root) / GOALS_DIR
    stem = f"episode_{episode_index:06d}"
    paths = []
    for cam, image in images.items():
        buf = io.BytesIO()
        Image.fromarray(np.asarray(image, dtype=np.uint8)).save(buf, format="PNG")
        path = folder / f"{stem}.{cam}.png"
        write_bytes_atomic(path, buf.getvalue())
        paths.append(path)
    meta = {"episode_index": episode_index, "images": [p.name for p in paths], **record}
    path = folder / f"{stem}.json"
    write_bytes_atomic(path, json.dumps(meta, indent=2).encode())
    return [*paths, path]
