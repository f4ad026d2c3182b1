"""Build the scripted policy a `val_scripted` teleoperator runs (play, an expert, or random)."""

from __future__ import annotations

from typing import Any

import numpy as np

from val_lerobot.constants import ACTION_NAMES
from val_lerobot.errors import UserError

RANDOM = "random"
PLAY = "play"


class RandomPolicy:
    """Uniform random actions in [-1, 1]^4 (no privileged state; for smoke tests and timing)."""

    def __init__(self, seed: int) -> None:
        self._rng = np.random.default_rng(seed)

    def reset(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> None:
        return None

    def act(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        return self._rng.uniform(-1.0, 1.0, size=len(ACTION_NAMES)).astype(np.float32)


def check_policy_name(name: str) -> None:
    """UserError unless `name` is "play", "random" or a task of sim/tasks.py."""
    from val_lerobot.sim.tasks import TASKS

    if name not in (PLAY, RANDOM) and name not in TASKS:
        raise UserError(
            f"unknown scripted policy {name!r} for teleop.policy; expected {PLAY!r}, {RANDOM!r} or a task: "
            + ", ".join(sorted(TASKS))
        )


def make_scripted_policy(name: str, env, seed: int, noise: float):
    """The policy called `name` for `env` (which must expose `unwrapped.privileged()` unless random)."""
    check_policy_name(name)
    if name == RANDOM:
        return RandomPolicy(seed)
    if name == PLAY:
        from val_lerobot.sim.play import PlayPolicy

        return PlayPolicy(env, seed=seed, noise=noise)
    from val_lerobot.sim.experts import make_expert

    return make_expert(name, env, seed)


def task_label(name: str) -> str:
    """The episode's task string for a scripted policy (constants.TASK convention)."""
    return name if name in (PLAY, RANDOM) else f"expert:{name}"
