"""Dataset features of a recording, and one recorded frame, for our sim robot or any LeRobot robot.

The sim robot records exactly the schema of val-collect (datasets/features.py: image, state,
environment state, action, reward, done, scene seed and split). Any other robot records its
cameras as observation.images.<camera>, its scalar observations as observation.state, its
scalar actions as action (LeRobot's convention), and next.done. Frames follow val-collect's
layout: frame t holds o_t and the action a_t sent in it; one last frame holds o_T with a zero
action and next.done = True.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from val_lerobot.constants import (
    ACTION,
    CAMERA,
    DONE,
    OBS_ENV_STATE,
    OBS_IMAGE,
    OBS_STATE,
    REWARD,
    SCENE_SEED,
    SCENE_SPLIT,
    SPLIT_IDS,
    STATE_NAMES,
    TASK,
)
from val_lerobot.errors import UserError

IMAGES_PREFIX = "observation.images."


def is_sim_robot(robot) -> bool:
    """A robot that knows its scene (our val_sim_sawyer): it can reset to a scene seed."""
    return all(hasattr(type(robot), a) for a in ("start_episode", "environment_state", "scene_seed", "scene_split"))


def _scalar_names(features: dict[str, Any]) -> list[str]:
    return [k for k, v in features.items() if v is float]


def _camera_shapes(features: dict[str, Any]) -> dict[str, tuple]:
    return {k: tuple(v) for k, v in features.items() if isinstance(v, tuple)}


class FrameSchema:
    """The dataset features of a robot, and how to turn (observation, action) into a frame."""

    def __init__(self, robot, video: bool = False) -> None:
        self.sim = is_sim_robot(robot)
        self.state_names = _scalar_names(robot.observation_features)
        self.action_names = _scalar_names(robot.action_features)
        self.cameras = _camera_shapes(robot.observation_features)
        if not self.action_names:
            raise UserError(f"robot type {robot.name!r} has no scalar action features to record")
        if self.sim:
            from val_lerobot.datasets.features import collect_features

            if self.state_names != list(STATE_NAMES) or list(self.cameras) != [CAMERA]:
                raise UserError(f"sim robot {robot.name!r} must expose state {STATE_NAMES} and camera {CAMERA!r}")
            size = self.cameras[CAMERA][0]
            self.features = collect_features(size, robot.environment_state_names, video=video)
        else:
            self.features = self._generic_features(video)

    def _generic_features(self, video: bool) -> dict[str, dict]:
        features: dict[str, dict] = {}
        for cam, shape in self.cameras.items():
            features[IMAGES_PREFIX + cam] = {
                "dtype": "video" if video else "image",
                "shape": shape,
                "names": ["height", "width", "channels"],
            }
        if self.state_names:
            features[OBS_STATE] = {"dtype": "float32", "shape": (len(self.state_names),), "names": self.state_names}
        features[ACTION] = {"dtype": "float32", "shape": (len(self.action_names),), "names": self.action_names}
        features[DONE] = {"dtype": "bool", "shape": (1,), "names": None}
        return features

    def action_of(self, sent: dict[str, Any]) -> np.ndarray:
        return np.array([float(sent[n]) for n in self.action_names], dtype=np.float32)

    def frame(self, robot, obs: dict[str, Any], action: np.ndarray, task: str, done: bool) -> dict[str, Any]:
        """One dataset frame: observation `obs` (robot.get_observation()), the action sent in it."""
        frame: dict[str, Any] = {TASK: task, ACTION: np.asarray(action, dtype=np.float32)}
        if self.state_names:
            frame[OBS_STATE] = np.array([float(obs[n]) for n in self.state_names], dtype=np.float32)
        frame[DONE] = np.array([done], dtype=bool)
        if self.sim:
            frame[OBS_IMAGE] = np.asarray(obs[CAMERA], dtype=np.uint8)
            frame[OBS_ENV_STATE] = robot.environment_state()
            frame[REWARD] = np.zeros(1, dtype=np.float32)  # the env has no reward; learners compute theirs
            frame[SCENE_SEED] = np.array([robot.scene_seed], dtype=np.int64)
            frame[SCENE_SPLIT] = np.array([SPLIT_IDS[robot.scene_split]], dtype=np.int64)
        else:
            for cam in self.cameras:
                frame[IMAGES_PREFIX + cam] = np.asarray(obs[cam], dtype=np.uint8)
        return frame

    def zero_action(self) -> np.ndarray:
        return np.zeros(len(self.action_names), dtype=np.float32)
