"""Fixtures for the model tests: structured 48x48 images and a tiny on-disk LeRobotDataset."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from val_lerobot.constants import ACTION, ACTION_NAMES, OBS_IMAGE, OBS_STATE, STATE_NAMES, TASK

FPS = 5


def blob_images(n: int, size: int = 48, seed: int = 0) -> torch.Tensor:
    """n images (n, 3, size, size) in [0, 1]: a coloured background and a coloured square."""
    g = torch.Generator().manual_seed(seed)
    bg = torch.rand(n, 3, 1, 1, generator=g) * 0.5
    fg = 0.5 + torch.rand(n, 3, 1, 1, generator=g) * 0.5
    img = bg.expand(n, 3, size, size).clone()
    s = size // 4
    pos = torch.randint(0, size - s, (n, 2), generator=g)
    for k in range(n):
        y, x = pos[k].tolist()
        img[k, :, y : y + s, x : x + s] = fg[k]
    return img


def write_tiny_dataset(root: Path, episodes: int = 2, frames: int = 6, repo_id: str = "val-test/models") -> Path:
    """A finalized LeRobotDataset v3.0 with OBS_IMAGE (48x48x3 image), OBS_STATE and ACTION (4,)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    features = {
        OBS_IMAGE: {"dtype": "image", "shape": (48, 48, 3), "names": ["height", "width", "channel"]},
        OBS_STATE: {"dtype": "float32", "shape": (4,), "names": list(STATE_NAMES)},
        ACTION: {"dtype": "float32", "shape": (4,), "names": list(ACTION_NAMES)},
    }
    ds = LeRobotDataset.create(repo_id, fps=FPS, features=features, root=root, use_videos=False)
    imgs = (blob_images(episodes * frames, seed=3) * 255).round().to(torch.uint8).permute(0, 2, 3, 1).numpy()
    rng = np.random.default_rng(0)
    for e in range(episodes):
        for t in range(frames):
            ds.add_frame({
                OBS_IMAGE: imgs[e * frames + t],
                OBS_STATE: rng.standard_normal(4).astype(np.float32),
                ACTION: rng.uniform(-1, 1, 4).astype(np.float32),
                TASK: "play",
            })
        ds.save_episode()
    ds.finalize()
    return root
