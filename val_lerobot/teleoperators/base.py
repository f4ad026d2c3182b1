"""Common base of our teleoperators: an end-effector delta action (dx, dy, dz, gripper) in [-1, 1]."""

from __future__ import annotations

from typing import Any

import numpy as np
from lerobot.teleoperators import Teleoperator
from lerobot.utils.errors import DeviceNotConnectedError

from val_lerobot.actions import action_dict, action_vector  # noqa: F401  (part of this module's API)
from val_lerobot.constants import ACTION_NAMES
from val_lerobot.teleoperators.events import EpisodeEvent

GRIPPER_OPEN = -1.0
"""Gripper action component that opens the gripper."""
GRIPPER_CLOSED = 1.0
"""Gripper action component that closes the gripper."""


def apply_deadzone(value: float, deadzone: float) -> float:
    """Zero inside |value| < deadzone, rescaled outside so the output still spans [-1, 1] continuously."""
    magnitude = abs(value)
    if magnitude < deadzone:
        return 0.0
    return float(np.sign(value) * min(1.0, (magnitude - deadzone) / (1.0 - deadzone)))


class GripperToggle:
    """A gripper that flips between open and closed on each button press (press = rising edge)."""

    def __init__(self) -> None:
        self.closed = False

    def toggle(self) -> None:
        self.closed = not self.closed

    def reset(self) -> None:
        self.closed = False

    @property
    def command(self) -> float:
        return GRIPPER_CLOSED if self.closed else GRIPPER_OPEN


class DeltaTeleoperator(Teleoperator):
    """A LeRobot Teleoperator whose action is (dx, dy, dz, gripper) in [-1, 1], plus episode events.

    Subclasses implement `_connect`, `_disconnect` and `_read_action`. Episode-control events
    (end early / re-record / stop) queue up in `self._events` and are drained by `episode_events()`;
    LeRobot's own `lerobot-record` simply ignores them.
    """

    def __init__(self, config) -> None:
        super().__init__(config)
        self.config = config
        self._connected = False
        self._events: list[EpisodeEvent] = []
        self._gripper = GripperToggle()
        """Gripper state for devices that toggle it with a button (keyboard, SpaceMouse, gamepad)."""

    # --- LeRobot Teleoperator API ---------------------------------------------------------
    @property
    def action_features(self) -> dict:
        return {name: float for name in ACTION_NAMES}

    @property
    def feedback_features(self) -> dict:
        return {}

    @property
    def is_connected(self) -> bool:
        return self._connected

    @property
    def is_calibrated(self) -> bool:
        return True  # nothing to calibrate: every device reports its own neutral position

    def calibrate(self) -> None:
        return None

    def configure(self) -> None:
        return None

    def connect(self, calibrate: bool = True) -> None:
        if self._connected:
            return
        self._connect()
        self._connected = True

    def disconnect(self) -> None:
        if not self._connected:
            return
        self._connected = False
        self._disconnect()

    def get_action(self) -> dict[str, float]:
        if not self._connected:
            raise DeviceNotConnectedError(f"{self} is not connected; call connect() first")
        return action_dict(self._read_action())

    def send_feedback(self, feedback: dict[str, Any]) -> None:
        return None

    # --- episode control -------------------------------------------------------------------
    def episode_events(self) -> set[EpisodeEvent]:
        """Events raised since the last call (read the device first so none are missed)."""
        if self._connected:
            self._poll()
        events, self._events = set(self._events), []
        return events

    def start_episode(self) -> None:
        """Called by val-record before each episode (the gripper starts open)."""
        self._events.clear()
        self._gripper.reset()

    # --- for subclasses ----------------------------------------------------------------
    def _emit(self, event: EpisodeEvent) -> None:
        self._events.append(event)

    def _poll(self) -> None:
        """Read pending input without producing an action (default: nothing to read)."""

    def _connect(self) -> None:
        raise NotImplementedError

    def _disconnect(self) -> None:
        raise NotImplementedError

    def _read_action(self) -> np.ndarray:
        raise NotImplementedError
