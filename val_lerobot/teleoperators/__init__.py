"""LeRobot Teleoperator plugins whose action is the end-effector delta (dx, dy, dz, gripper).

Importing this package registers the TeleoperatorConfig types `val_scripted`, `val_keyboard`,
`val_spacemouse` and `val_gamepad` (device libraries are imported only on connect), so
`lerobot-record --teleop.discover_packages_path=val_lerobot.teleoperators --teleop.type=...`
finds them.
"""

from val_lerobot.teleoperators import gamepad, keyboard, scripted, spacemouse
from val_lerobot.teleoperators.base import DeltaTeleoperator, action_dict, action_vector
from val_lerobot.teleoperators.events import EpisodeEvent
from val_lerobot.teleoperators.gamepad import EvdevGamepad, EvdevGamepadConfig
from val_lerobot.teleoperators.keyboard import TerminalKeyboard, TerminalKeyboardConfig
from val_lerobot.teleoperators.scripted import ScriptedTeleop, ScriptedTeleopConfig
from val_lerobot.teleoperators.spacemouse import SpaceMouse, SpaceMouseConfig
from val_lerobot.teleoperators.unavailable import DeviceUnavailableError

__all__ = [
    "DeltaTeleoperator",
    "DeviceUnavailableError",
    "EpisodeEvent",
    "EvdevGamepad",
    "EvdevGamepadConfig",
    "ScriptedTeleop",
    "ScriptedTeleopConfig",
    "SpaceMouse",
    "SpaceMouseConfig",
    "TerminalKeyboard",
    "TerminalKeyboardConfig",
    "action_dict",
    "action_vector",
    "gamepad",
    "keyboard",
    "scripted",
    "spacemouse",
]
