"""A tiny stand-in for the Sawyer scene with the same observation dict, for fast data-path tests.

Registered as `FAKE_ENV_ID`. No physics and no renderer: the end effector integrates the
action, the image is a deterministic function of the scene seed and the end-effector position.
It follows the sim contract's interface (reset options, obs keys, info, `close`).
"""

from __future__ import annotations

import os
import time
from typing import Any

import gymnasium as gym
import numpy as np

from val_lerobot.constants import ACTION_SCALE, ENV_OBS_ENV_STATE, ENV_OBS_IMAGE, ENV_OBS_STATE

FAKE_ENV_ID = "val_lerobot/FakeSawyer-v0"
STEP_DELAY_VAR = "VAL_FAKE_ENV_STEP_DELAY"
"""Seconds each step sleeps (default 0): lets a test interrupt a collection midway."""
FAKE_ENV_STATE_NAMES = ["drawer_opening", "button_pressed", "object_x", "object_y", "object_z"]


class FakeSawyerEnv(gym.Env):
    """Deterministic per scene seed; images carry noise so that lossy storage would show."""

    metadata = {"render_modes": []}

    def __init__(self, scene_seed: int = 0, image_size: int = 48, max_episode_steps: int = 75, **_: Any):
        self.image_size = image_size
        self.max_episode_steps = max_episode_steps
        self.env_state_names = list(FAKE_ENV_STATE_NAMES)
        n = len(self.env_state_names)
        self.observation_space = gym.spaces.Dict(
            {
                ENV_OBS_IMAGE: gym.spaces.Box(0, 255, (image_size, image_size, 3), np.uint8),
                ENV_OBS_STATE: gym.spaces.Box(-np.inf, np.inf, (4,), np.float32),
                ENV_OBS_ENV_STATE: gym.spaces.Box(-np.inf, np.inf, (n,), np.float32),
            }
        )
        self.action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
        self.scene_seed = scene_seed
        self._t = 0
        self._delay = float(os.environ.get(STEP_DELAY_VAR, "0"))
        self._ee = np.zeros(4, np.float32)
        self._background = np.zeros((image_size, image_size, 3), np.uint8)

    def _obs(self) -> dict[str, np.ndarray]:
        img = self._background.copy()
        s = self.image_size
        px = int(np.clip((self._ee[0] + 0.5) * s, 0, s - 1))
        py = int(np.clip((self._ee[1] + 0.5) * s, 0, s - 1))
        img[max(py - 2, 0) : py + 3, max(px - 2, 0) : px + 3] = (255, 0, 0)
        env_state = np.array(
            [self._ee[2], float(self._ee[3] > 0.5), self._ee[0], self._ee[1], 0.02], dtype=np.float32
        )
        return {ENV_OBS_IMAGE: img, ENV_OBS_STATE: self._ee.copy(), ENV_OBS_ENV_STATE: env_state}

    def _info(self) -> dict[str, Any]:
        from val_lerobot.sim.splits import split_of

        return {"scene_seed": self.scene_seed, "split": split_of(self.scene_seed), "tasks": ["open_drawer"]}

    def reset(self, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if options and "scene_seed" in options:
            self.scene_seed = int(options["scene_seed"])
        rng = np.random.default_rng(self.scene_seed)
        self._background = rng.integers(0, 256, self._background.shape, dtype=np.uint8)
        self._ee = np.concatenate([rng.uniform(-0.2, 0.2, 3), [0.0]]).astype(np.float32)
        self._t = 0
        return self._obs(), self._info()

    def step(self, action):
        a = np.asarray(action, dtype=np.float32)
        self._ee[:3] = np.clip(self._ee[:3] + ACTION_SCALE * a[:3], -0.5, 0.5)
        self._ee[3] = float(np.clip((a[3] + 1) / 2, 0, 1))
        self._t += 1
        if self._delay:
            time.sleep(self._delay)
        return self._obs(), 0.0, False, self._t >= self.max_episode_steps, self._info()


if FAKE_ENV_ID not in gym.registry:
    gym.register(FAKE_ENV_ID, entry_point=FakeSawyerEnv, disable_env_checker=True)
