"""Config of the 3Dconnexion SpaceMouse teleoperator (registered as `val_spacemouse`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.teleoperators import TeleoperatorConfig


@TeleoperatorConfig.register_subclass("val_spacemouse")
@dataclass(kw_only=True)
class SpaceMouseConfig(TeleoperatorConfig):
    """A 3Dconnexion SpaceMouse (the paper's real-robot device) read through `hidapi`."""

    vendor_id: int | None = None
    """USB vendor id of the device; None = the first known 3Dconnexion SpaceMouse found."""
    product_id: int | None = None
    """USB product id of the device; None = any known SpaceMouse model."""
    deadzone: float = 0.1
    """Normalized deflection below which an axis reads 0 (the cap never rests exactly at 0)."""
    scale: float = 1.0
    """Gain from normalized deflection to the action component (the result is clipped to [-1, 1])."""
    flip: tuple[bool, bool, bool] = (False, False, False)
    """Reverse the mapped dx, dy, dz (e.g. a device mounted facing the robot)."""

    def __post_init__(self) -> None:
        if not 0.0 <= self.deadzone < 1.0:
            raise ValueError(f"deadzone must be in [0, 1), got {self.deadzone}")
        if self.scale <= 0:
            raise ValueError(f"scale must be > 0, got {self.scale}")
