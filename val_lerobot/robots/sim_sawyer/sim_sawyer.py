"""The simulated Sawyer: the MuJoCo scene (sim/env.py) behind LeRobot's Robot API.

Observation: the camera frame under constants.CAMERA ((H, W, 3) uint8) and the scalar state
features STATE_NAMES (ee x, y, z in m, gripper opening in [0, 1]); LeRobot's recorder stores
them as observation.images.front and observation.state. Action: ACTION_NAMES (dx, dy, dz,
gripper) in [-1, 1]. The ground-truth scene state, the scene seed and its split are available
to val-record through `environment_state()`, `scene_seed` and `scene_split` (not to LeRobot's
recorder, which has no place for them). `start_episode(seed)` resets to a (new) scene; under
`lerobot-record`, which never resets a robot, all episodes continue in the scene of
`scene_seed`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from lerobot.robots import Robot
from lerobot.utils.errors import DeviceAlreadyConnectedError, DeviceNotConnectedError

from val_lerobot.actions import action_dict, action_vector
from val_lerobot.constants import (
    CAMERA,
    ENV_OBS_ENV_STATE,
    ENV_OBS_IMAGE,
    ENV_OBS_STATE,
    GYM_ENV_ID,
    STATE_NAMES,
)
from val_lerobot.robots import features as sawyer_features
from val_lerobot.robots.sim_sawyer.config_sim_sawyer import SimSawyerConfig
from val_lerobot.sim import live


def make_sim_env(scene_seed: int, image_size: int):
    """The registered gymnasium env of the scene (sim/env.py)."""
    import gymnasium as gym

    import val_lerobot.sim.env  # noqa: F401  (registers GYM_ENV_ID)

    return gym.make(GYM_ENV_ID, scene_seed=scene_seed, image_size=image_size, disable_env_checker=True)


class SimCamera:
    """The scene's fixed camera as a LeRobot-style camera: the frame of the latest observation."""

    def __init__(self, robot: "SimSawyer", size: int) -> None:
        self._robot = robot
        self.width = self.height = size
        self.fps = None  # frames come with each control step

    @property
    def is_connected(self) -> bool:
        return self._robot.is_connected

    def read(self) -> np.ndarray:
        return self._robot.env_observation[ENV_OBS_IMAGE]

    async_read = read


class SimSawyer(Robot):
    """A LeRobot Robot driving the simulated scene; one MuJoCo renderer per robot."""

    config_class = SimSawyerConfig
    name = "val_sim_sawyer"

    def __init__(self, config: SimSawyerConfig) -> None:
        super().__init__(config)
        self.config = config
        self.env = None
        self.env_observation: dict[str, np.ndarray] = {}
        self.env_info: dict[str, Any] = {}
        self.episode_index = -1
        """Increments at each scene reset (connect is reset 0); scripted teleoperators follow it."""
        self.cameras = {CAMERA: SimCamera(self, config.image_size)}

    # --- features -------------------------------------------------------------------------
    @property
    def observation_features(self) -> dict:
        return sawyer_features.observation_features(self.config.image_size)

    @property
    def action_features(self) -> dict:
        return sawyer_features.action_features()

    # --- lifecycle ------------------------------------------------------------------------
    @property
    def is_connected(self) -> bool:
        return self.env is not None

    def connect(self, calibrate: bool = True) -> None:
        if self.is_connected:
            raise DeviceAlreadyConnectedError(f"{self} is already connected")
        self.env = make_sim_env(self.config.scene_seed, self.config.image_size)
        self.episode_index = -1
        self.start_episode(self.config.scene_seed)
        live.register(self)

    @property
    def is_calibrated(self) -> bool:
        return True  # a simulator needs no calibration

    def calibrate(self) -> None:
        return None

    def configure(self) -> None:
        return None

    def disconnect(self) -> None:
        if not self.is_connected:
            raise DeviceNotConnectedError(f"{self} is not connected")
        live.unregister(self)
        env, self.env = self.env, None
        env.close()

    # --- episodes and scene -----------------------------------------------------------------
    def start_episode(self, scene_seed: int | None = None) -> dict[str, Any]:
        """Reset to the scene of `scene_seed` (None: the current scene); returns the env's info."""
        self._require_connected()
        if scene_seed is None:
            scene_seed = self.scene_seed if self.env_info else self.config.scene_seed
        self.env_observation, self.env_info = self.env.reset(options={"scene_seed": int(scene_seed)})
        self.episode_index += 1
        return self.env_info

    @property
    def scene_seed(self) -> int:
        return int(self.env_info["scene_seed"])

    @property
    def scene_split(self) -> str:
        return str(self.env_info["split"])

    @property
    def environment_state_names(self) -> list[str]:
        from val_lerobot.sim.state import ENV_STATE_NAMES

        return list(ENV_STATE_NAMES)

    def environment_state(self) -> np.ndarray:
        """Ground-truth scene state of the latest observation (sim/state.py ENV_STATE_NAMES)."""
        self._require_connected()
        return np.asarray(self.env_observation[ENV_OBS_ENV_STATE], dtype=np.float32)

    # --- control ----------------------------------------------------------------------------
    def get_observation(self) -> dict[str, Any]:
        self._require_connected()
        state = np.asarray(self.env_observation[ENV_OBS_STATE], dtype=np.float32)
        obs: dict[str, Any] = {name: float(v) for name, v in zip(STATE_NAMES, state)}
        obs[CAMERA] = self.env_observation[ENV_OBS_IMAGE]
        return obs

    def send_action(self, action: dict[str, Any]) -> dict[str, float]:
        self._require_connected()
        vector = np.clip(action_vector(action), -1.0, 1.0)
        self.env_observation, _reward, _terminated, _truncated, self.env_info = self.env.step(vector)
        # The env's time limit does not apply here: the recorder decides when an episode ends.
        return action_dict(vector)

    def _require_connected(self) -> None:
        if not self.is_connected:
            raise DeviceNotConnectedError(f"{self} is not connected; call connect() first")
