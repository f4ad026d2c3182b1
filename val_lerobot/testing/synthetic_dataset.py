"""Small synthetic LeRobotDataset v3.0 datasets with our feature keys, for tests and benchmarks.

Built with LeRobot's own writer (`LeRobotDataset.create` / `add_frame` / `save_episode` /
`finalize`), so they are ordinary LeRobot datasets; frames are random noise from a seeded
generator, so two builds with the same arguments hold the same values.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from val_lerobot.constants import (
    ACTION,
    ACTION_NAMES,
    IMAGE_SIZE,
    OBS_IMAGE,
    OBS_STATE,
    SCENE_SEED,
    SCENE_SPLIT,
    SPLIT_IDS,
    STATE_NAMES,
    TASK,
)


@dataclass
class EpisodeSpec:
    task: str
    """LeRobot task string of the episode ("play", "expert:<task>")."""
    scene_seed: int
    split: str = "train"
    """A key of SPLIT_IDS."""
    frames: int = 6


@dataclass
class SyntheticSpec:
    repo_id: str = "val-test/tiny"
    fps: int = 5
    image_size: int = IMAGE_SIZE
    robot_type: str = "val_sim_sawyer"
    episodes: list[EpisodeSpec] = field(default_factory=lambda: [
        EpisodeSpec("play", scene_seed=100, split="train", frames=6),
        EpisodeSpec("expert:open_drawer", scene_seed=9001, split="heldout", frames=5),
    ])
    rng_seed: int = 0


def synthetic_features(image_size: int = IMAGE_SIZE) -> dict:
    """LeRobot feature spec: an image camera, state/action float32 (4,), scene seed/split int64 (1,)."""
    return {
        OBS_IMAGE: {"dtype": "image", "shape": (image_size, image_size, 3), "names": ["height", "width", "channel"]},
        OBS_STATE: {"dtype": "float32", "shape": (4,), "names": list(STATE_NAMES)},
        ACTION: {"dtype": "float32", "shape": (4,), "names": list(ACTION_NAMES)},
        SCENE_SEED: {"dtype": "int64", "shape": (1,), "names": None},
        SCENE_SPLIT: {"dtype": "int64", "shape": (1,), "names": None},
    }


def make_synthetic_dataset(root: str | Path, spec: SyntheticSpec | None = None) -> Path:
    """Write a finalized dataset to `root` (which must not exist) and return `root`."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    spec = spec or SyntheticSpec()
    root = Path(root)
    ds = LeRobotDataset.create(spec.repo_id, fps=spec.fps, features=synthetic_features(spec.image_size),
                               root=root, robot_type=spec.robot_type, use_videos=False)
    rng = np.random.default_rng(spec.rng_seed)
    size = spec.image_size
    for ep in spec.episodes:
        for _ in range(ep.frames):
            ds.add_frame({
                OBS_IMAGE: rng.integers(0, 256, (size, size, 3), dtype=np.uint8),
                OBS_STATE: rng.standard_normal(4).astype(np.float32),
                ACTION: rng.uniform(-1, 1, 4).astype(np.float32),
                SCENE_SEED: np.array([ep.scene_seed], dtype=np.int64),
                SCENE_SPLIT: np.array([SPLIT_IDS[ep.split]], dtype=np.int64),
                TASK: ep.task,
            })
        ds.save_episode()
    ds.finalize()
    return root
