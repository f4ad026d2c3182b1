"""The env a recipe's online and evaluate phases act in: the built-in simulator or a real robot.

Both come out of `make_env` with the same reset/step API, so the phases never ask which one
they have; what they do ask is `is_real(env)`, for the two things only a simulator has (scene
seeds that rebuild a scene, and ground truth to judge success by).
"""

from __future__ import annotations

import logging
from typing import Any

from val_lerobot import constants as K
from val_lerobot.errors import UserError

log = logging.getLogger(__name__)

ENV_STEP_LIMIT = 10_000
"""The sim env's own time limit; episode lengths are set by each rollout (experts need ~75 steps,
policies get online/evaluate.episode_steps)."""


def make_sim_env(image_size: int):
    import gymnasium as gym

    import val_lerobot.sim as _sim  # registers the env id

    del _sim
    return gym.make(K.GYM_ENV_ID, image_size=image_size, max_episode_steps=ENV_STEP_LIMIT)


def _split(robot: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    options = dict(robot)
    robot_type = options.pop("type", None)
    if not isinstance(robot_type, str):
        raise UserError("a real robot needs robot.type=<registered LeRobot robot type>, e.g. robot.type=val_sawyer")
    return robot_type, options


def check_robot(robot: dict[str, Any]) -> None:
    """Build (not connect) the robot's config: wrong options fail at the start of a run, not hours in."""
    from val_lerobot.envs.devices import robot_config

    robot_config(*_split(robot))


def make_robot_env(robot: dict[str, Any], image_size: int, reset: str = "prompt", prompt=None):
    """A LeRobot robot (`{"type": ..., **options}`) connected and wrapped as a `RobotEnv`."""
    from val_lerobot.envs.devices import make_robot
    from val_lerobot.robots.robot_env import HumanPrompt, RobotEnv

    robot_type, options = _split(robot)
    device = make_robot(robot_type, options)
    prompt = prompt or HumanPrompt()
    hook = prompt.reset_scene if reset == "prompt" else None
    log.info("connecting to the %s robot", robot_type)
    device.connect()
    try:
        return RobotEnv(device, image_size, between_episodes=hook)
    except Exception:
        device.disconnect()
        raise


def make_env(run):
    """The env of a run: cfg.env == "sim" -> the simulator, "real" -> cfg.robot behind RobotEnv."""
    cfg = run.cfg
    if cfg.env == "real":
        return make_robot_env(cfg.robot, cfg.data.image_size, cfg.real.reset)
    return make_sim_env(cfg.data.image_size)


def is_real(env) -> bool:
    from val_lerobot.robots.robot_env import RobotEnv

    return isinstance(getattr(env, "unwrapped", env), RobotEnv)
