"""LeRobot's env config of the simulator: `lerobot-eval --env.type=val_sawyer --env.task=open_drawer`.

Importing this module registers the `val_sawyer` EnvConfig (LeRobot's CLIs import it through the
`lerobot_policy_val` plugin, plugins/ in the repository). `lerobot.envs.factory.make_env` then builds
`constants.GYM_GOAL_ENV_ID` (sim/goal_env.py): each episode a held-out scene affording the task, the goal
image of a scripted expert there as `observation.images.goal`, success from the task's predicate at
the episode's last step (`info["is_success"]`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs.types import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig

from val_lerobot.constants import ACTION, CAMERA, CONTROL_HZ, GOAL_IMAGE, GYM_GOAL_ENV_ID, IMAGE_SIZE, OBS_IMAGE, OBS_STATE
from val_lerobot.errors import UserError
from val_lerobot.sim.goal_env import GOAL_CAMERA

ENV_TYPE = "val_sawyer"
"""The `--env.type` name."""


@EnvConfig.register_subclass(ENV_TYPE)
@dataclass
class ValSawyerEnv(EnvConfig):
    """The simulated Sawyer scene, one task per config, goal images from scripted experts."""

    task: str | None = "open_drawer"
    """The task (sim/tasks.py): open_drawer, close_drawer, press_button, lift_object, place_in_box, place_in_drawer."""
    fps: int = CONTROL_HZ
    """Control rate (Hz)."""
    episode_length: int = 65
    """Control steps per episode; success is judged at the last one (val-eval's episode_steps)."""
    split: str = "heldout"
    """Scenes are drawn from "heldout" (evaluation) or "train"."""
    image_size: int = IMAGE_SIZE
    """Side of the camera and goal images; the policy's VQ-VAE must read this size."""
    goal_noise: float = 0.0
    """Action noise of the expert that makes each goal image (action units)."""
    goal_frame: str = "at_object"
    """Where the expert's hand is in the goal image: "at_object" or "home"."""
    start_noise: float = 0.0
    """The hand starts within +-start_noise m per axis of home (0: at home)."""
    features: dict[str, PolicyFeature] = field(default_factory=dict)
    features_map: dict[str, str] = field(default_factory=lambda: {
        ACTION: ACTION,
        "agent_pos": OBS_STATE,
        f"pixels/{CAMERA}": OBS_IMAGE,
        f"pixels/{GOAL_CAMERA}": GOAL_IMAGE,
    })

    def __post_init__(self) -> None:
        from val_lerobot.sim.tasks import TASK_NAMES

        if self.task not in TASK_NAMES:
            raise UserError(f"env.task={self.task!r}; expected one of: {', '.join(TASK_NAMES)}")
        if self.split not in ("train", "heldout"):
            raise UserError(f"env.split={self.split!r}; expected train or heldout")
        if self.episode_length < 1:
            raise UserError(f"env.episode_length must be >= 1, got {self.episode_length}")
        image = PolicyFeature(type=FeatureType.VISUAL, shape=(self.image_size, self.image_size, 3))
        self.features = {
            ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(4,)),
            "agent_pos": PolicyFeature(type=FeatureType.STATE, shape=(4,)),
            f"pixels/{CAMERA}": image,
            f"pixels/{GOAL_CAMERA}": image,
        }

    @property
    def package_name(self) -> str:
        return "val_lerobot.sim"

    @property
    def gym_id(self) -> str:
        return GYM_GOAL_ENV_ID

    @property
    def gym_kwargs(self) -> dict:
        return {
            "task": self.task,
            "split": self.split,
            "image_size": self.image_size,
            "goal_noise": self.goal_noise,
            "goal_frame": self.goal_frame,
            "start_noise": self.start_noise,
            "max_episode_steps": self.episode_length,
        }
