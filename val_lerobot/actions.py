"""The end-effector action (dx, dy, dz, gripper) as the flat dict LeRobot's Robot and Teleoperator
APIs pass around, and back: robots and teleoperators both use it, so it lives below them."""

from __future__ import annotations

from typing import Any

import numpy as np

from val_lerobot.constants import ACTION_NAMES


def action_dict(vector: np.ndarray | list[float]) -> dict[str, float]:
    """(dx, dy, dz, gripper) as the flat dict LeRobot's Robot/Teleoperator API passes around."""
    values = np.clip(np.asarray(vector, dtype=np.float64).reshape(-1), -1.0, 1.0)
    if values.shape != (len(ACTION_NAMES),):
        raise ValueError(f"expected an action of {len(ACTION_NAMES)} values {ACTION_NAMES}, got shape {values.shape}")
    return {name: float(v) for name, v in zip(ACTION_NAMES, values)}


def action_vector(action: dict[str, Any]) -> np.ndarray:
    """The flat action dict back to a float32 (4,) vector, in ACTION_NAMES order."""
    missing = [n for n in ACTION_NAMES if n not in action]
    if missing:
        raise KeyError(f"action is missing {missing}; expected keys {ACTION_NAMES}")
    return np.array([float(action[n]) for n in ACTION_NAMES], dtype=np.float32)
