"""The one rollout loop: run a policy in a gymnasium-style env for one episode.

Collection, recording, online RL and evaluation all call `rollout`, for the simulator and for
a real robot wrapped as an env alike. Every policy (scripted or learned) follows one protocol:

    policy.reset(obs, info)            # once, after env.reset
    action = policy.act(obs, info)     # float32 (4,) in [-1, 1], once per control step

After its first action a policy may end the episode itself by returning None from `act` (a
goal-reaching agent that sees it has arrived); the observation it was shown is then the last.

An `Episode` keeps the T+1 observations o_0..o_T (the final observation matters: it is the
goal image of an expert trajectory and the state success is judged on) and the T actions,
rewards and infos between them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

import numpy as np

from val_lerobot.constants import ENV_OBS_ENV_STATE, ENV_OBS_IMAGE, ENV_OBS_STATE
from val_lerobot.errors import UserError

ACTION_DIM = 4
"""(dx, dy, dz, gripper)."""


class Policy(Protocol):
    """What `rollout` needs from a policy."""

    def reset(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> None: ...

    def act(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray | None: ...


OnStep = Callable[[int, dict, np.ndarray, float, dict], "bool | None"]
"""`on_step(t, next_obs, action, reward, info)` after each env step; returning True ends the episode."""


@dataclass
class Episode:
    """One episode: T+1 observations and the T transitions between them."""

    observations: dict[str, np.ndarray]
    """Per observation key, the stacked o_0..o_T: shape (T+1, ...)."""
    actions: np.ndarray
    """float32 (T, 4): a_t was executed in o_t and led to o_{t+1}."""
    rewards: np.ndarray
    """float32 (T,): reward returned by the env for a_t."""
    terminated: bool
    """The env reported a terminal state at the last step."""
    truncated: bool
    """The env truncated (time limit) at the last step."""
    scene_seed: int
    """Seed of the scene the episode ran in."""
    infos: list[dict[str, Any]] = field(default_factory=list)
    """info of reset followed by the info of each step: T+1 dicts."""
    stopped: bool = False
    """The policy ended the episode itself (returned None) before max_steps."""

    @property
    def num_steps(self) -> int:
        """T, the number of actions executed."""
        return int(self.actions.shape[0])

    @property
    def images(self) -> np.ndarray:
        """uint8 (T+1, H, W, 3)."""
        return self.observations[ENV_OBS_IMAGE]

    @property
    def states(self) -> np.ndarray:
        """float32 (T+1, 4): robot proprioception."""
        return self.observations[ENV_OBS_STATE]

    @property
    def env_states(self) -> np.ndarray:
        """float32 (T+1, N): ground-truth scene state (sim only)."""
        return self.observations[ENV_OBS_ENV_STATE]

    @property
    def final_observation(self) -> dict[str, np.ndarray]:
        """o_T (e.g. the goal image of an expert trajectory)."""
        return {k: v[-1] for k, v in self.observations.items()}


def check_action(action: Any, step: int) -> np.ndarray:
    """The policy's action as float32 (4,) clipped to [-1, 1]; UserError for a wrong shape or NaN."""
    a = np.asarray(action)
    if a.shape != (ACTION_DIM,):
        raise UserError(f"policy returned an action of shape {a.shape} at step {step}; expected ({ACTION_DIM},)")
    a = a.astype(np.float32, copy=False)
    if not np.all(np.isfinite(a)):
        raise UserError(f"policy returned a non-finite action {a.tolist()} at step {step}")
    # Out-of-range actions are clipped (a learned Gaussian policy may overshoot), not refused.
    return np.clip(a, -1.0, 1.0)


def _copy_obs(obs: dict[str, Any]) -> dict[str, np.ndarray]:
    return {k: np.array(v, copy=True) for k, v in obs.items()}


def rollout(
    env: Any,
    policy: Policy,
    max_steps: int,
    scene_seed: int,
    on_step: OnStep | None = None,
    hand_offset: np.ndarray | None = None,
) -> Episode:
    """Reset `env` into scene `scene_seed` (the hand `hand_offset` m from home, if given: a sim option),
    run `policy` for at most `max_steps` control steps.

    The episode ends at `max_steps`, when the env terminates or truncates, when `on_step`
    returns True, or when the policy returns None instead of an action (not before its first).
    """
    if max_steps < 1:
        raise UserError(f"max_steps must be >= 1, got {max_steps}")
    options: dict[str, Any] = {"scene_seed": int(scene_seed)}
    if hand_offset is not None:
        options["hand_offset"] = hand_offset
    obs, info = env.reset(options=options)
    policy.reset(obs, info)
    observations = [_copy_obs(obs)]
    actions: list[np.ndarray] = []
    rewards: list[float] = []
    infos = [info]
    terminated = truncated = stopped = False
    for t in range(max_steps):
        proposed = policy.act(obs, info)
        if proposed is None:
            if t == 0:
                raise UserError("the policy ended its episode before its first action (act returned None at step 0)")
            stopped = True
            break
        action = check_action(proposed, t)
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(_copy_obs(obs))
        actions.append(action)
        rewards.append(float(reward))
        infos.append(info)
        stop = on_step(t, obs, action, float(reward), info) if on_step is not None else None
        if terminated or truncated or stop:
            break
    stacked = {k: np.stack([o[k] for o in observations]) for k in observations[0]}
    return Episode(
        observations=stacked,
        actions=np.stack(actions).astype(np.float32),
        rewards=np.asarray(rewards, dtype=np.float32),
        terminated=bool(terminated),
        truncated=bool(truncated),
        scene_seed=int(scene_seed),
        infos=infos,
        stopped=stopped,
    )
