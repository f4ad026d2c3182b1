"""Safety limits the driver enforces on every command, whatever the policy asks for.

Pure functions of the measured state and the requested velocity, applied by the command streamer
at its own rate (so a limit holds between two policy actions too):

- `limit_speed`: the end-effector linear velocity is scaled down to at most `max_speed` (m/s).
- `workspace_filter`: on each axis, a velocity that would carry the end effector out of the
  workspace box within `lookahead` seconds (or further out, if it is already outside) is zeroed;
  the other axes keep moving, and motion back into the box is always allowed.
- `limit_joint_speed`: joint velocities are scaled down together (direction kept) so that none
  exceeds `max_joint_speed` (rad/s).
- `joint_limit_violation`: the first joint within `margin` of a joint limit, or None.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from val_lerobot.errors import UserError


class SawyerSafetyStop(UserError):
    """The driver stopped the arm: the message says what happened and where (joint, topic, bridge)."""


def limit_speed(v: np.ndarray, max_speed: float) -> np.ndarray:
    """v scaled down so that |v| <= max_speed."""
    speed = float(np.linalg.norm(v))
    return v if speed <= max_speed or speed == 0.0 else v * (max_speed / speed)


def workspace_filter(p: np.ndarray, v: np.ndarray, low: np.ndarray, high: np.ndarray, lookahead: float) -> np.ndarray:
    """v with each axis zeroed where p + v * lookahead would leave [low, high] moving outwards."""
    predicted = p + v * lookahead
    leaving_high = (predicted > high) & (v > 0)
    leaving_low = (predicted < low) & (v < 0)
    out = v.copy()
    out[leaving_high | leaving_low] = 0.0
    return out


def limit_joint_speed(qdot: np.ndarray, max_joint_speed: float) -> np.ndarray:
    """qdot scaled uniformly so that max |qdot_i| <= max_joint_speed."""
    peak = float(np.max(np.abs(qdot))) if qdot.size else 0.0
    return qdot if peak <= max_joint_speed or peak == 0.0 else qdot * (max_joint_speed / peak)


@dataclass(frozen=True)
class JointLimitHit:
    joint: str
    position: float
    limit: float
    side: str
    """"lower" or "upper"."""


def joint_limit_violation(
    q: np.ndarray, lower: np.ndarray, upper: np.ndarray, margin: float, names: tuple[str, ...]
) -> JointLimitHit | None:
    """The first joint with q_i < lower_i + margin or q_i > upper_i - margin, or None."""
    for i, name in enumerate(names):
        if q[i] < lower[i] + margin:
            return JointLimitHit(name, float(q[i]), float(lower[i]), "lower")
        if q[i] > upper[i] - margin:
            return JointLimitHit(name, float(q[i]), float(upper[i]), "upper")
    return None
