"""Terminal keyboard teleoperator (`val_keyboard`): works in a plain terminal, over SSH, without X."""

from val_lerobot.teleoperators.keyboard.config_keyboard import TerminalKeyboardConfig
from val_lerobot.teleoperators.keyboard.keyboard import TerminalKeyboard
from val_lerobot.teleoperators.keyboard.terminal import TerminalKeys, decode_keys

__all__ = ["TerminalKeyboard", "TerminalKeyboardConfig", "TerminalKeys", "decode_keys"]
