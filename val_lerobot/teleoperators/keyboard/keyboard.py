"""Terminal keyboard teleoperator: translation keys, a gripper toggle and episode control.

Keys (lower or upper case):
    w / s  or  Up / Down       +x / -x  (away from / towards the robot base)
    a / d  or  Left / Right    +y / -y
    r / f                      +z / -z  (up / down)
    space                      toggle the gripper (starts open)
    Enter                      end the episode now and keep it
    Backspace                  end the episode now and record it again
    q  or  Esc                 stop recording (the current episode is kept)

A terminal reports key presses only (no releases): a translation key counts as held for
`hold_s` after its last press; the terminal's key auto-repeat keeps it held.
"""

from __future__ import annotations

import time

import numpy as np

from val_lerobot.teleoperators.base import DeltaTeleoperator
from val_lerobot.teleoperators.events import EpisodeEvent
from val_lerobot.teleoperators.keyboard.config_keyboard import TerminalKeyboardConfig
from val_lerobot.teleoperators.keyboard.terminal import TerminalKeys

TRANSLATION_KEYS: dict[str, tuple[int, float]] = {
    "w": (0, +1.0),
    "up": (0, +1.0),
    "s": (0, -1.0),
    "down": (0, -1.0),
    "a": (1, +1.0),
    "left": (1, +1.0),
    "d": (1, -1.0),
    "right": (1, -1.0),
    "r": (2, +1.0),
    "f": (2, -1.0),
}
"""key -> (action component, sign)."""
GRIPPER_KEY = " "
EVENT_KEYS: dict[str, EpisodeEvent] = {
    "enter": EpisodeEvent.END_EPISODE,
    "backspace": EpisodeEvent.RERECORD,
    "q": EpisodeEvent.STOP,
    "esc": EpisodeEvent.STOP,
}


class TerminalKeyboard(DeltaTeleoperator):
    """A LeRobot Teleoperator reading keys from a terminal (no X display needed)."""

    config_class = TerminalKeyboardConfig
    name = "val_keyboard"

    def __init__(self, config: TerminalKeyboardConfig, clock=time.perf_counter) -> None:
        super().__init__(config)
        self._keys = TerminalKeys(config.tty)
        self._clock = clock
        # Per component: time of the last press of the + key and of the - key, and whether a
        # press arrived since the last action (so a tap always yields one step of motion).
        self._last_press = np.full((3, 2), -np.inf)
        self._fresh = np.zeros((3, 2), dtype=bool)

    def _connect(self) -> None:
        self._keys.open()

    def _disconnect(self) -> None:
        self._keys.close()

    def start_episode(self) -> None:
        super().start_episode()
        self._last_press[:] = -np.inf
        self._fresh[:] = False

    def _poll(self) -> None:
        now = self._clock()
        for key in self._keys.read():
            if key in TRANSLATION_KEYS:
                axis, sign = TRANSLATION_KEYS[key]
                side = 0 if sign > 0 else 1
                self._last_press[axis, side] = now
                self._fresh[axis, side] = True
            elif key == GRIPPER_KEY:
                self._gripper.toggle()
            elif key in EVENT_KEYS:
                self._emit(EVENT_KEYS[key])

    def _read_action(self) -> np.ndarray:
        self._poll()
        now = self._clock()
        held = self._fresh | (now - self._last_press < self.config.hold_s)
        self._fresh[:] = False
        translation = self.config.speed * (held[:, 0].astype(float) - held[:, 1].astype(float))
        return np.array([*translation, self._gripper.command], dtype=np.float32)
