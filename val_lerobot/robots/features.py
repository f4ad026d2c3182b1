"""The LeRobot features every Sawyer robot (simulated or real) declares, so their datasets match."""

from __future__ import annotations

from val_lerobot.constants import ACTION_NAMES, CAMERA, STATE_NAMES


def observation_features(image_size: int) -> dict:
    """Scalar state components (ee x, y, z, gripper) and the camera frame (H, W, 3)."""
    return {**{name: float for name in STATE_NAMES}, CAMERA: (image_size, image_size, 3)}


def action_features() -> dict:
    """(dx, dy, dz, gripper), each a float in [-1, 1]."""
    return {name: float for name in ACTION_NAMES}
