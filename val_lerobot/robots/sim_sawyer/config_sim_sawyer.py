"""Config of the simulated Sawyer robot (registered as `val_sim_sawyer`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.robots import RobotConfig

from val_lerobot.constants import IMAGE_SIZE


@RobotConfig.register_subclass("val_sim_sawyer")
@dataclass(kw_only=True)
class SimSawyerConfig(RobotConfig):
    """The MuJoCo Sawyer scene behind LeRobot's Robot API."""

    scene_seed: int = 0
    """Scene seed after connect (layout, colours, object); val-record moves to a new seed per episode."""
    image_size: int = IMAGE_SIZE
    """Side in pixels of the square camera image."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.image_size < 8:
            raise ValueError(f"image_size must be >= 8 pixels, got {self.image_size}")
        if self.scene_seed < 0:
            raise ValueError(f"scene_seed must be >= 0, got {self.scene_seed}")
