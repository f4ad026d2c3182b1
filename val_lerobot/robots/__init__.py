"""LeRobot Robot plugins: `val_sim_sawyer` (the MuJoCo scene behind the Robot API).

Importing this package registers the RobotConfig types, so
`lerobot-record --robot.discover_packages_path=val_lerobot.robots --robot.type=val_sim_sawyer`
finds them. The simulator itself is imported only on connect.
"""

from val_lerobot.robots import sim_sawyer
from val_lerobot.robots.sim_sawyer import SimSawyer, SimSawyerConfig
from val_lerobot.robots import sawyer  # the real Sawyer over rosbridge (`val_sawyer`)

__all__ = ["SimSawyer", "SimSawyerConfig", "sim_sawyer"]
