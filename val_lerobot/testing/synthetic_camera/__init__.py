"""A LeRobot camera that needs no hardware: deterministic synthetic frames (`type: val_synthetic`).

For tests and benchmarks of robot plugins whose cameras would otherwise be real devices.
"""

from val_lerobot.testing.synthetic_camera.config_synthetic_camera import SyntheticCameraConfig
from val_lerobot.testing.synthetic_camera.synthetic_camera import SyntheticCamera

__all__ = ["SyntheticCamera", "SyntheticCameraConfig"]
