"""The LeRobotDataset v3.0 feature schema of our trajectories, and episode -> frame columns.

Frame layout of one episode with T actions (see docs/datasets.md): T+1 frames. Frame t < T holds
o_t, the action a_t executed in it and the reward of a_t; the last frame holds the final
observation o_T with a zero placeholder action (never executed) and reward 0. `next.done` is
True on the last frame only.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from val_lerobot.constants import (
    ACTION,
    ACTION_NAMES,
    CONTROL_HZ,
    DONE,
    ENV_OBS_ENV_STATE,
    ENV_OBS_IMAGE,
    ENV_OBS_STATE,
    OBS_ENV_STATE,
    OBS_IMAGE,
    OBS_STATE,
    REWARD,
    SCENE_SEED,
    SCENE_SPLIT,
    SPLIT_IDS,
    STATE_NAMES,
)
from val_lerobot.errors import UserError
from val_lerobot.rollout import Episode

FPS = CONTROL_HZ
"""Dataset frame rate = control rate (constants.CONTROL_HZ)."""


def collect_features(image_size: int, env_state_names: Sequence[str] | None, video: bool = False) -> dict[str, dict]:
    """LeRobot `features` dict for our trajectories (LeRobot adds index/timestamp/... itself).

    `env_state_names` None: a real robot's episodes, which have no ground-truth scene state.
    """
    if image_size < 8:
        raise UserError(f"image_size must be >= 8 pixels, got {image_size}")
    if env_state_names is None:
        feats = collect_features(image_size, ["_"], video)
        del feats[OBS_ENV_STATE]
        return feats
    names = list(env_state_names)
    if not names:
        raise UserError("the environment state has no named components (sim/state.py ENV_STATE_NAMES)")
    return {
        OBS_IMAGE: {
            "dtype": "video" if video else "image",
            "shape": (image_size, image_size, 3),
            "names": ["height", "width", "channels"],
        },
        OBS_STATE: {"dtype": "float32", "shape": (len(STATE_NAMES),), "names": list(STATE_NAMES)},
        OBS_ENV_STATE: {"dtype": "float32", "shape": (len(names),), "names": names},
        ACTION: {"dtype": "float32", "shape": (len(ACTION_NAMES),), "names": list(ACTION_NAMES)},
        REWARD: {"dtype": "float32", "shape": (1,), "names": None},
        DONE: {"dtype": "bool", "shape": (1,), "names": None},
        SCENE_SEED: {"dtype": "int64", "shape": (1,), "names": None},
        SCENE_SPLIT: {"dtype": "int64", "shape": (1,), "names": None},
    }


def episode_columns(episode: Episode, split: str, features: dict[str, dict]) -> dict[str, np.ndarray]:
    """Per-feature arrays of an episode's T+1 frames, checked against `features`."""
    n = episode.num_steps + 1
    if split not in SPLIT_IDS:
        raise UserError(f"unknown split {split!r}; expected one of {', '.join(SPLIT_IDS)}")
    actions = np.zeros((n, episode.actions.shape[1]), dtype=np.float32)
    actions[:-1] = episode.actions
    rewards = np.zeros((n, 1), dtype=np.float32)
    rewards[:-1, 0] = episode.rewards
    done = np.zeros((n, 1), dtype=bool)
    done[-1] = True
    cols = {
        OBS_IMAGE: episode.observations[ENV_OBS_IMAGE],
        OBS_STATE: episode.observations[ENV_OBS_STATE],
        ACTION: actions,
        REWARD: rewards,
        DONE: done,
        SCENE_SEED: np.full((n, 1), episode.scene_seed, dtype=np.int64),
        SCENE_SPLIT: np.full((n, 1), SPLIT_IDS[split], dtype=np.int64),
    }
    if OBS_ENV_STATE in features:
        cols[OBS_ENV_STATE] = episode.observations[ENV_OBS_ENV_STATE]
    for key, col in cols.items():
        ft = features[key]
        want_dtype = np.uint8 if ft["dtype"] in ("image", "video") else np.dtype(ft["dtype"])
        if col.shape != (n, *ft["shape"]):
            raise UserError(f"episode feature '{key}' has shape {col.shape[1:]}; expected {tuple(ft['shape'])}")
        if col.dtype != want_dtype:
            raise UserError(f"episode feature '{key}' has dtype {col.dtype}; expected {np.dtype(want_dtype)}")
        if col.dtype.kind == "f" and not np.all(np.isfinite(col)):
            raise UserError(f"episode feature '{key}' contains NaN or inf (scene seed {episode.scene_seed})")
    return cols
