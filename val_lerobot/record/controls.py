"""Episode control while recording: events from the teleoperator and from terminal keys."""

from __future__ import annotations

import logging
import sys

from val_lerobot.teleoperators.events import EpisodeEvent
from val_lerobot.teleoperators.keyboard import TerminalKeyboard, TerminalKeys
from val_lerobot.teleoperators.keyboard.keyboard import EVENT_KEYS

log = logging.getLogger(__name__)


def _stdin_is_terminal() -> bool:
    try:
        return sys.stdin is not None and sys.stdin.isatty()
    except (ValueError, OSError):
        return False


class EpisodeControls:
    """Merges the teleoperator's episode events with Enter / Backspace / q typed in the terminal."""

    def __init__(self, teleop, terminal_keys: bool) -> None:
        self._teleop = teleop if hasattr(teleop, "episode_events") else None
        self._keys: TerminalKeys | None = None
        # The keyboard teleoperator reads the terminal itself; a second reader would steal its keys.
        if terminal_keys and not isinstance(teleop, TerminalKeyboard) and _stdin_is_terminal():
            self._keys = TerminalKeys()

    @property
    def help(self) -> str:
        if isinstance(self._teleop, TerminalKeyboard) or self._keys is not None:
            return "keys: Enter = end episode, Backspace = re-record it, q = stop"
        return "Ctrl-C stops (the episode in progress is discarded)"

    def open(self) -> None:
        if self._keys is not None:
            self._keys.open()

    def close(self) -> None:
        if self._keys is not None:
            self._keys.close()

    def poll(self) -> set[EpisodeEvent]:
        events: set[EpisodeEvent] = set()
        if self._teleop is not None:
            events |= self._teleop.episode_events()
        if self._keys is not None:
            events |= {EVENT_KEYS[k] for k in self._keys.read() if k in EVENT_KEYS}
        return events
