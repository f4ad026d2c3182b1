"""Config of the terminal keyboard teleoperator (registered as `val_keyboard`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.teleoperators import TeleoperatorConfig


@TeleoperatorConfig.register_subclass("val_keyboard")
@dataclass(kw_only=True)
class TerminalKeyboardConfig(TeleoperatorConfig):
    """Drive (dx, dy, dz, gripper) from a plain terminal; see keyboard/keyboard.py for the keys."""

    tty: str | None = None
    """Terminal device to read keys from; None = stdin when it is a terminal, else /dev/tty."""
    speed: float = 1.0
    """Magnitude in (0, 1] of a translation component while its key is held."""
    hold_s: float = 0.25
    """A key counts as held this long after its last press (terminals send no key-release events;
    key auto-repeat refreshes it). A tap always moves for at least one control step."""

    def __post_init__(self) -> None:
        if not 0.0 < self.speed <= 1.0:
            raise ValueError(f"speed must be in (0, 1], got {self.speed}")
        if self.hold_s < 0:
            raise ValueError(f"hold_s must be >= 0, got {self.hold_s}")
