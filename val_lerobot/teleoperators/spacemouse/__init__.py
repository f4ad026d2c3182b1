"""3Dconnexion SpaceMouse teleoperator (`val_spacemouse`) through the `hidapi` package."""

from val_lerobot.teleoperators.spacemouse.config_spacemouse import SpaceMouseConfig
from val_lerobot.teleoperators.spacemouse.spacemouse import SpaceMouse

__all__ = ["SpaceMouse", "SpaceMouseConfig"]
