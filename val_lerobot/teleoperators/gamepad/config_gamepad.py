"""Config of the gamepad teleoperator (registered as `val_gamepad`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.teleoperators import TeleoperatorConfig


@TeleoperatorConfig.register_subclass("val_gamepad")
@dataclass(kw_only=True)
class EvdevGamepadConfig(TeleoperatorConfig):
    """A gamepad / joystick read through Linux evdev (no display needed)."""

    device: str | None = None
    """Input device path such as /dev/input/event5; None = the first gamepad found."""
    deadzone: float = 0.1
    """Normalized stick deflection below which an axis reads 0."""
    scale: float = 1.0
    """Gain from normalized deflection to the action component (the result is clipped to [-1, 1])."""

    def __post_init__(self) -> None:
        if not 0.0 <= self.deadzone < 1.0:
            raise ValueError(f"deadzone must be in [0, 1), got {self.deadzone}")
        if self.scale <= 0:
            raise ValueError(f"scale must be > 0, got {self.scale}")
