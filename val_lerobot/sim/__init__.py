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

# The env truncates itself (its max_episode_steps argument, default 75); the spec states the same
# horizon so that `env.spec.max_episode_steps` tells gymnasium users (and TimeLimit agrees with it).
if _GYM_ENV_ID not in _gym.registry:
    _gym.register(id=_GYM_ENV_ID, entry_point="val_lerobot.sim.env:SawyerAffordanceEnv", max_episode_steps=75)
if _GYM_GOAL_ENV_ID not in _gym.registry:
    _gym.register(id=_GYM_GOAL_ENV_ID, entry_point="val_lerobot.sim.goal_env:SawyerGoalEnv", max_episode_steps=65)
