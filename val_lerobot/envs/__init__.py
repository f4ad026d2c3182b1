"""What a policy acts in: the built-in simulator or a LeRobot robot wrapped as an env, and the
builders of LeRobot devices (robots, teleoperators) from their registered type and options."""

from val_lerobot.envs.make import ENV_STEP_LIMIT, check_robot, is_real, make_env, make_robot_env, make_sim_env

__all__ = ["ENV_STEP_LIMIT", "check_robot", "is_real", "make_env", "make_robot_env", "make_sim_env"]
