"""A LeRobot `Robot` with an end-effector action, wrapped as the gymnasium-style env `rollout` drives.

This is how the recipe layer reaches a real robot: the online and evaluate phases (and val-eval)
call `env.reset(options={"scene_seed": s})` and `env.step(action)` exactly as they do in the
simulator. What differs is behind the wrapper:

- `reset` sends the robot home (`reset_to_home()` when the robot has one) and then asks a human,
  through `between_episodes`, to put the scene back (the paper's human-in-the-loop resets);
- `step` sends `(dx, dy, dz, gripper)` and waits for the next tick of a drift-free 5 Hz clock
  before reading the next observation, so one step is one control period on the robot;
- there is no ground truth: the reward is 0, `env_state` is absent, and success is judged by a
  person (`HumanJudge`) instead of a predicate.

Any LeRobot robot whose action features are `ACTION_NAMES` and whose observation holds the
`STATE_NAMES` scalars and the `CAMERA` frame fits (the Sawyer driver and the sim robot do).
"""

from __future__ import annotations

import logging
import sys
import time
from collections.abc import Callable
from typing import IO, Any

import numpy as np

from val_lerobot.constants import ACTION_NAMES, CAMERA, CONTROL_HZ, ENV_OBS_IMAGE, ENV_OBS_STATE, STATE_NAMES
from val_lerobot.errors import UserError

log = logging.getLogger(__name__)

ResetHook = Callable[[int, int], None]
"""`between_episodes(episode_index, scene_seed)`: called after homing, before the first observation."""


class StopRequested(UserError):
    """The person at the robot asked to stop (typed q at a prompt)."""


class HumanPrompt:
    """Questions to the person at the robot on a terminal: reset the scene, did it succeed?

    Reads answers line by line from `stdin` (so a test, or a foot pedal that types, can answer);
    a closed input is an error naming the unattended alternative, never a silent "yes".
    """

    def __init__(self, stdin: IO[str] | None = None, stdout: IO[str] | None = None):
        self.stdin = stdin or sys.stdin
        self.stdout = stdout or sys.stderr

    def ask(self, question: str) -> str:
        self.stdout.write(question)
        self.stdout.flush()
        line = self.stdin.readline()
        if not line:
            raise UserError(
                "the robot's prompt got no answer (standard input is closed); run in a terminal, "
                "or give real.reset=none for unattended episodes"
            )
        answer = line.strip().lower()
        if answer in ("q", "quit", "stop"):
            raise StopRequested("stopped at the operator's request (q at the prompt)")
        return answer

    def reset_scene(self, episode: int, scene_seed: int) -> None:
        self.ask(f"[episode {episode}, scene {scene_seed}] arm is home: reset the scene, then press Enter (q stops) ")

    def judge_goal(self, goal, episode, index: int) -> bool:
        """eval.success.Judge: ask whether episode `index` reached `goal` (its task named)."""
        return self.judge(goal.task, index)

    def judge(self, task: str, episode: int) -> bool:
        while True:
            answer = self.ask(f"[episode {episode}] did the robot reach the goal ({task})? [y/n] ")
            if answer in ("y", "yes", "n", "no"):
                return answer.startswith("y")
            self.stdout.write("  please answer y or n\n")


class RobotEnv:
    """A connected LeRobot robot as a gymnasium-style env (reset / step / close)."""

    def __init__(
        self,
        robot: Any,
        image_size: int,
        between_episodes: ResetHook | None = None,
        control_hz: float = CONTROL_HZ,
        clock: Callable[[], float] | None = None,
        sleep: Callable[[float], None] | None = None,
    ):
        from val_lerobot.robots.scheduler import RateScheduler

        missing = [n for n in ACTION_NAMES if n not in robot.action_features]
        if missing:
            raise UserError(
                f"robot {robot.name!r} has no end-effector action {missing} (its actions: "
                f"{', '.join(robot.action_features)}); VAL needs (dx, dy, dz, gripper)"
            )
        feats = robot.observation_features
        absent = [n for n in (*STATE_NAMES, CAMERA) if n not in feats]
        if absent:
            raise UserError(f"robot {robot.name!r} observes no {absent} (it observes {', '.join(feats)})")
        self.robot = robot
        self.image_size = int(image_size)
        self.between_episodes = between_episodes
        self.control_hz = float(control_hz)
        self.episodes = 0
        # A fresh drift-free clock per episode (record/ is imported here, not at module level: its
        # package pulls in the whole recorder).
        self._new_clock = lambda: RateScheduler(self.control_hz, clock=clock or time.perf_counter, sleep=sleep or time.sleep)
        self._scheduler = None
        self.unwrapped = self

    # -- gymnasium-style API ---------------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        scene = int((options or {}).get("scene_seed", 0))
        if not self.robot.is_connected:
            self.robot.connect()
        home = getattr(self.robot, "reset_to_home", None)
        if callable(home):
            home()
        if self.between_episodes is not None:
            self.between_episodes(self.episodes, scene)
        self.episodes += 1
        self._scheduler = self._new_clock()
        self._scheduler.wait()  # tick 0: the first observation
        return self._observe(), {"scene_seed": scene, "tasks": [], "real_robot": True}

    def step(self, action: np.ndarray) -> tuple[dict, float, bool, bool, dict]:
        if self._scheduler is None:
            raise UserError("RobotEnv.step before reset")
        a = np.asarray(action, dtype=np.float32).reshape(-1)
        self.robot.send_action({name: float(v) for name, v in zip(ACTION_NAMES, a)})
        self._scheduler.wait()  # the action runs for one control period
        return self._observe(), 0.0, False, False, {}

    def close(self) -> None:
        if getattr(self.robot, "is_connected", False):
            self.robot.disconnect()

    # -- helpers ---------------------------------------------------------------------------
    def _observe(self) -> dict[str, np.ndarray]:
        obs = self.robot.get_observation()
        image = np.asarray(obs[CAMERA])
        want = (self.image_size, self.image_size, 3)
        if image.shape != want or image.dtype != np.uint8:
            raise UserError(
                f"robot {self.robot.name!r} camera '{CAMERA}' gave a {image.dtype} frame of shape {image.shape}; "
                f"expected uint8 {want} (set the robot's image_size to the recipe's data.image_size)"
            )
        state = np.array([obs[n] for n in STATE_NAMES], dtype=np.float32)
        return {ENV_OBS_IMAGE: image, ENV_OBS_STATE: state}
