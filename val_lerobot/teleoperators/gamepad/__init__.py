"""Gamepad teleoperator (`val_gamepad`) through Linux evdev."""

from val_lerobot.teleoperators.gamepad.config_gamepad import EvdevGamepadConfig
from val_lerobot.teleoperators.gamepad.gamepad import EvdevGamepad

__all__ = ["EvdevGamepad", "EvdevGamepadConfig"]
