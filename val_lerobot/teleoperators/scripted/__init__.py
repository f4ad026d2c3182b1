"""Scripted teleoperator (`val_scripted`): play policy / task experts, for headless recording."""

from val_lerobot.teleoperators.scripted.config_scripted import ScriptedTeleopConfig
from val_lerobot.teleoperators.scripted.scripted import ScriptedTeleop

__all__ = ["ScriptedTeleop", "ScriptedTeleopConfig"]
