"""Config of the scripted teleoperator (registered as `val_scripted`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.teleoperators import TeleoperatorConfig


@TeleoperatorConfig.register_subclass("val_scripted")
@dataclass(kw_only=True)
class ScriptedTeleopConfig(TeleoperatorConfig):
    """The play policy or a task expert as a teleoperator, for headless recording in the simulator."""

    policy: str = "play"
    """"play" (the scripted play policy), a task name from sim/tasks.py (that task's expert),
    or "random" (uniform random actions; needs no privileged state)."""
    seed: int = 0
    """Seed of the policy's randomness; episode k uses seed + k."""
    noise: float = 0.1
    """Action noise of the play policy (ignored by experts and "random")."""
    end_when_finished: bool = False
    """End the episode (keeping it) as soon as a task expert has finished its script and holds
    still: the last frame is then the expert's goal image. Ignored by play and random."""
    robot_id: str | None = None
    """id of the connected val_sim_sawyer robot to read the simulator from; None = the only one."""
