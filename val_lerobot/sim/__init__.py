"""The simulated Sawyer affordance scene: procedural scenes, the gymnasium env, task predicates.

Importing this package registers the env under `constants.GYM_ENV_ID`, so
`gymnasium.make("val_lerobot/SawyerAffordance-v0", scene_seed=3)` works after
`import val_lerobot.sim`. MuJoCo is only imported when an env is made.
"""

import gymnasium as _gym

from val_lerobot.constants import GYM_ENV_ID as _GYM_ENV_ID

if _GYM_ENV_ID not in _gym.registry:
    # Truncation is the env's own (max_episode_steps argument), so no TimeLimit wrapper here.
    _gym.register(id=_GYM_ENV_ID, entry_point="val_lerobot.sim.env:SawyerAffordanceEnv")
