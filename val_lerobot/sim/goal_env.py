"""A task in a scene, given to the learner as a goal image: the env `lerobot-eval --env.type=val_sawyer` runs.

Every `reset(seed=k)` draws a scene of `split` (held-out by default) that affords `task`, rolls out the
task's scripted expert there (seeded from k; `goal_noise` adds action noise) and keeps the expert's last
frame as the goal image and its simulator state as what success is judged against. The episode then
starts in the same scene. Observations follow LeRobot's conventions:

    {"pixels": {"front": camera frame, "goal": goal image}, "agent_pos": (ee x, y, z, gripper)}

which `lerobot.envs.utils.preprocess_observation` turns into `observation.images.front`,
`observation.images.goal` and `observation.state`. `info["is_success"]` is the task's predicate
(sim/tasks.py) on the current state against the goal's, so the value at the episode's last step is the
evaluation protocol's success at the fixed horizon. The simulator state itself is never observed.
The horizon is the spec's `max_episode_steps` (TimeLimit), 65 by default, as `val-eval`'s episode_steps.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from val_lerobot.constants import CAMERA, CONTROL_HZ, ENV_OBS_ENV_STATE, ENV_OBS_IMAGE, ENV_OBS_STATE, IMAGE_SIZE
from val_lerobot.sim.env import SPLITS, SawyerAffordanceEnv
from val_lerobot.sim.tasks import TASK_NAMES, TASKS

GOAL_CAMERA = "goal"
"""Key of the goal image under "pixels" (LeRobot: `observation.images.goal`)."""
SCENE_TRIES = 200
"""Scenes drawn at most per reset before giving up on finding one that affords the task."""
EXPERT_TRIES = 3
"""Expert seeds tried per scene before drawing another scene (an expert may fail its own predicate)."""


class SawyerGoalEnv(gym.Env):
    """Reach the goal image of `task` in a drawn scene; reward 0.0, `info["is_success"]` from the predicate.

    Args:
        task: one of sim/tasks.py's TASK_NAMES.
        split: scenes come from "heldout" (evaluation, the default) or "train".
        image_size: side of the camera and goal images (pixels).
        goal_noise: std of the expert's action noise when it makes the goal (action units); 0: the
            expert's own seeded variation only.
        goal_frame: "at_object" (the hand stays where the task left it, as the paper's goal images) or
            "home" (the expert parks the hand at the reset pose first); eval/goals.py explains both.
        start_noise: the hand starts at a uniform offset within +-start_noise m per axis of home.
        scene_seed: evaluate in this one scene only (it must afford the task); None: draw per reset.
        render_mode: only "rgb_array" (the current camera frame).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": CONTROL_HZ}

    def __init__(
        self,
        task: str = "open_drawer",
        split: str = "heldout",
        image_size: int = IMAGE_SIZE,
        goal_noise: float = 0.0,
        goal_frame: str = "at_object",
        start_noise: float = 0.0,
        scene_seed: int | None = None,
        render_mode: str | None = "rgb_array",
    ):
        super().__init__()
        from val_lerobot.sim.starts import MAX_HAND_OFFSET

        if task not in TASKS:
            raise ValueError(f"task must be one of {', '.join(TASK_NAMES)}, got {task!r}")
        if split not in SPLITS:
            raise ValueError(f"split must be one of {sorted(SPLITS)}, got {split!r}")
        if goal_frame not in ("at_object", "home"):
            raise ValueError(f"goal_frame must be 'at_object' or 'home', got {goal_frame!r}")
        if not 0.0 <= goal_noise <= 10.0:
            raise ValueError(f"goal_noise must be in [0, 10] (action units), got {goal_noise}")
        if not 0.0 <= start_noise <= MAX_HAND_OFFSET:
            raise ValueError(f"start_noise must be within 0..{MAX_HAND_OFFSET} m, got {start_noise}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.task = task
        """The task's name (LeRobot reads an env's `task`)."""
        self.task_description = TASKS[task].description
        self.split, self.goal_noise, self.goal_frame, self.start_noise = split, float(goal_noise), goal_frame, float(start_noise)
        self.fixed_scene = None if scene_seed is None else int(scene_seed)
        self.render_mode = render_mode
        self.image_size = int(image_size)
        self.scene_env = SawyerAffordanceEnv(scene_seed=self.fixed_scene, image_size=self.image_size,
                                             max_episode_steps=None, split=split)
        image = gym.spaces.Box(0, 255, (self.image_size, self.image_size, 3), np.uint8)
        self.observation_space = gym.spaces.Dict({
            "pixels": gym.spaces.Dict({CAMERA: image, GOAL_CAMERA: image}),
            "agent_pos": self.scene_env.observation_space[ENV_OBS_STATE],
        })
        self.action_space = self.scene_env.action_space
        self.goal_image = np.zeros((self.image_size, self.image_size, 3), np.uint8)
        self.goal_state: np.ndarray | None = None
        self.scene_seed: int | None = None
        self.expert_seed: int | None = None

    # --- gymnasium API ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = options or {}
        fixed = options.get("scene_seed", self.fixed_scene)
        self._make_goal(None if fixed is None else int(fixed))
        reset_options: dict[str, Any] = {"scene_seed": self.scene_seed}
        if self.start_noise > 0:
            reset_options["hand_offset"] = self.np_random.uniform(-self.start_noise, self.start_noise, size=3)
        obs, info = self.scene_env.reset(options=reset_options)
        return self._observe(obs), self._info(obs)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.scene_env.step(action)
        return self._observe(obs), 0.0, False, False, self._info(obs)

    def render(self):
        return self.scene_env.render()

    def close(self):
        self.scene_env.close()

    # --- the goal ----------------------------------------------------------------------------------
    def _make_goal(self, scene: int | None) -> None:
        """Draw a scene affording the task (or use `scene`) and the expert's goal there."""
        from val_lerobot.errors import UserError
        from val_lerobot.sim.experts import run_expert

        park = None if self.goal_frame == "home" else False
        for _ in range(1 if scene is not None else SCENE_TRIES):
            candidate = scene if scene is not None else self.scene_env.draw_scene_from(self.np_random)
            _, info = self.scene_env.reset(options={"scene_seed": candidate})
            if self.task not in info["tasks"]:
                if scene is not None:
                    raise UserError(f"scene {scene} does not afford task {self.task!r} (it affords: "
                                    f"{', '.join(info['tasks']) or 'none'})")
                continue
            for _ in range(EXPERT_TRIES):
                expert_seed = int(self.np_random.integers(2**31))
                run = run_expert(self.scene_env, self.task, candidate, expert_seed, noise=self.goal_noise, park=park)
                if run.success:
                    final = run.episode.final_observation
                    self.goal_image = np.array(final[ENV_OBS_IMAGE], copy=True)
                    self.goal_state = np.array(final[ENV_OBS_ENV_STATE], copy=True)
                    self.scene_seed, self.expert_seed = int(candidate), expert_seed
                    return
        raise UserError(f"no goal for task {self.task!r}: its expert failed in "
                        f"{'scene ' + str(scene) if scene is not None else f'{SCENE_TRIES} drawn {self.split} scenes'}")

    def is_success(self, env_state: np.ndarray) -> bool:
        """The task's predicate on `env_state` against the goal's state."""
        return bool(TASKS[self.task].success(self.goal_state, env_state))

    def _observe(self, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        return {"pixels": {CAMERA: obs[ENV_OBS_IMAGE], GOAL_CAMERA: self.goal_image.copy()},
                "agent_pos": obs[ENV_OBS_STATE]}

    def _info(self, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        return {"is_success": self.is_success(obs[ENV_OBS_ENV_STATE]), "task": self.task,
                "scene_seed": self.scene_seed, "expert_seed": self.expert_seed, "split": self.split}
