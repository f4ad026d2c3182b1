"""`val_sim_sawyer`: the MuJoCo Sawyer scene as a LeRobot Robot plugin."""

from val_lerobot.robots.sim_sawyer.config_sim_sawyer import SimSawyerConfig
from val_lerobot.robots.sim_sawyer.sim_sawyer import SimSawyer

__all__ = ["SimSawyer", "SimSawyerConfig"]
