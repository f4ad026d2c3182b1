"""The simulated Sawyer affordance scene: procedural scenes, the gymnasium env, task predicates.

Importing this package (which `import val_lerobot` does) registers the env under
`constants.GYM_ENV_ID`, so `gymnasium.make("val_lerobot/SawyerAffordance-v0")` (a new training-split
scene per `reset(seed=...)`; `split="heldout"` for evaluation scenes, `scene_seed=3` for one fixed
scene) works, and the goal-conditioned task env under `constants.GYM_GOAL_ENV_ID` (what
`lerobot-eval --env.type=val_sawyer` runs). MuJoCo is only imported when an env is made.
"""

import gymnasium as _gym

from val_lerobot.constants import GYM_ENV_ID as _GYM_ENV_ID
from val_lerobot.constants import GYM_GOAL_ENV_ID as _GYM_GOAL_ENV_ID

# The horizon is the spec's (75 control steps), held by gymnasium's TimeLimit wrapper, so that
# `env.spec.max_episode_steps` says it and `gym.make(..., max_episode_steps=N)` changes it; the env made
# here does not truncate itself (max_episode_steps=None).
if _GYM_ENV_ID not in _gym.registry:
    _gym.register(id=_GYM_ENV_ID, entry_point="val_lerobot.sim.env:SawyerAffordanceEnv", max_episode_steps=75,
                  kwargs={"max_episode_steps": None})
if _GYM_GOAL_ENV_ID not in _gym.registry:
    _gym.register(id=_GYM_GOAL_ENV_ID, entry_point="val_lerobot.sim.goal_env:SawyerGoalEnv", max_episode_steps=65)
