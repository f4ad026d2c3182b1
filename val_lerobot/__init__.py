"""val_lerobot: Visuomotor Affordance Learning (VAL) on Hugging Face LeRobot."""

import os as _os
import sys as _sys

# Headless by default: MuJoCo picks its GL backend at import time, so choose EGL
# before anything imports mujoco, unless the user (or a display) says otherwise.
if "MUJOCO_GL" not in _os.environ and not _os.environ.get("DISPLAY"):
    _os.environ["MUJOCO_GL"] = "egl"

__version__ = "0.1.0"

# Registers the gymnasium ids (constants.GYM_ENV_ID, GYM_GOAL_ENV_ID): gymnasium only, no MuJoCo,
# no torch, so `gymnasium.make("val_lerobot/SawyerAffordance-v0")` works after `import val_lerobot`.
from val_lerobot import sim as _sim  # noqa: E402,F401

# LeRobot's CLIs import our plugins after draccus and before parsing: make that parse fast
# (val_lerobot/draccus_help.py). A plain `import val_lerobot` without LeRobot loaded skips it.
if "draccus" in _sys.modules:
    from val_lerobot.draccus_help import cache_help_sources as _cache_help_sources

    _cache_help_sources()
