"""The real Rethink Sawyer as a LeRobot robot plugin (`--robot.type=val_sawyer`), reached over rosbridge."""

from val_lerobot.robots.sawyer.config_sawyer import SawyerConfig
from val_lerobot.robots.sawyer.safety import SawyerSafetyStop
from val_lerobot.robots.sawyer.sawyer import Sawyer

__all__ = ["Sawyer", "SawyerConfig", "SawyerSafetyStop"]
