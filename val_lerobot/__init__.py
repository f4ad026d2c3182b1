"""val_lerobot: Visuomotor Affordance Learning (VAL) on Hugging Face LeRobot."""

import os as _os

# Headless by default: MuJoCo picks its GL backend at import time, so choose EGL
# before anything imports mujoco, unless the user (or a display) says otherwise.
if "MUJOCO_GL" not in _os.environ and not _os.environ.get("DISPLAY"):
    _os.environ["MUJOCO_GL"] = "egl"

__version__ = "0.1.0"

# Registers the gymnasium ids (constants.GYM_ENV_ID, GYM_GOAL_ENV_ID): gymnasium only, no MuJoCo,
# no torch, so `gymnasium.make("val_lerobot/SawyerAffordance-v0")` works after `import val_lerobot`.
from val_lerobot import sim as _sim  # noqa: E402,F401
