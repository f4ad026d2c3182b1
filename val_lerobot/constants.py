"""Names of dataset features, batch keys and environment observation keys, in one place.

Every module reads keys from here; no feature name is spelled as a string literal elsewhere.
"""

# --- Camera -------------------------------------------------------------------------------
CAMERA = "front"
"""Name of the fixed scene camera (sim) and the default camera of the real robot."""
IMAGE_SIZE = 48
"""Default square image size in pixels (the paper's 48x48)."""

# --- LeRobotDataset features --------------------------------------------------------------
OBS_IMAGE = f"observation.images.{CAMERA}"
"""Camera frame, uint8 HxWx3."""
OBS_STATE = "observation.state"
"""Robot proprioception: end-effector x, y, z (m, world frame) and gripper opening in [0, 1]."""
OBS_ENV_STATE = "observation.environment_state"
"""Ground-truth scene state (sim only); for evaluation and analysis, never for the learner."""
ACTION = "action"
"""(dx, dy, dz, gripper) in [-1, 1]; translation scaled to at most ACTION_SCALE m per step."""
REWARD = "next.reward"
DONE = "next.done"
SCENE_SEED = "scene.seed"
"""Per-frame int64 (1,): the integer seed that built the scene of this episode."""
SCENE_SPLIT = "scene.split"
"""Per-frame int64 (1,): SPLIT_IDS of the scene seed's split."""
TASK = "task"
"""LeRobot's per-frame task string; we store the episode label ("play", "expert:<task>")."""

STATE_NAMES = ["ee_x", "ee_y", "ee_z", "gripper"]
ACTION_NAMES = ["dx", "dy", "dz", "gripper"]

# --- Splits -------------------------------------------------------------------------------
SPLIT_IDS = {"train": 0, "heldout": 1}
"""Integer codes of scene splits as stored in SCENE_SPLIT."""

# --- Control ------------------------------------------------------------------------------
CONTROL_HZ = 5
"""Control rate of the paper's Sawyer (sim and real)."""
ACTION_SCALE = 0.05
"""Metres of end-effector translation for an action component of 1.0 (one control step)."""

# --- Environment observation dict keys (gymnasium env) ------------------------------------
ENV_OBS_IMAGE = "image"
ENV_OBS_STATE = "state"
ENV_OBS_ENV_STATE = "env_state"

GYM_ENV_ID = "val_lerobot/SawyerAffordance-v0"
"""Registered gymnasium id of the simulated scene."""
GYM_GOAL_ENV_ID = "val_lerobot/SawyerGoal-v0"
"""Registered gymnasium id of the goal-conditioned task env (sim/goal_env.py; LeRobot's `--env.type=val_sawyer`)."""

# --- Latent RL batches (policy val_awac, val_lerobot/rl) -----------------------------------
# Goal and next-state keys start with "observation." so LeRobot's processor pipelines keep them.
OBS_LATENT = "observation.latent"
"""z = phi(s): the VQ-VAE's continuous quantized latent of the current frame, float32 (720,)."""
NEXT_OBS_LATENT = "observation.next_latent"
"""z' = phi(s'): latent of the next frame of a transition, float32 (720,)."""
GOAL_LATENT = "observation.goal_latent"
"""z_g: latent of the goal, float32 (720,)."""
GOAL_IMAGE = "observation.images.goal"
"""Goal image, uint8 HxWx3 (or float CxHxW in [0, 1] in a policy batch), encoded by the VQ-VAE."""

# --- Latent batch keys (representation models, latent cache) ------------------------------
# The continuous latent of a frame is OBS_LATENT above; code indices live beside it.
LATENT_CODES = "observation.latent_codes"
"""VQ-VAE code indices of a frame, int64 (12, 12)."""
LATENT_CODES_0 = "observation.latent_codes_0"
"""Code indices of the first frame of the episode (PixelCNN conditioning), int64 (12, 12)."""
LATENT_CODES_T = "observation.latent_codes_t"
"""Code indices of the frame to model given the first one (PixelCNN target), int64 (12, 12)."""
