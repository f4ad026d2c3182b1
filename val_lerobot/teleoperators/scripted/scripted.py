"""Scripted teleoperator: the play policy or a task expert drives the simulated robot.

Scripted policies read the simulator's privileged state, so this teleoperator needs the
`val_sim_sawyer` robot of the same process: val-record hands it over with `attach(robot)`;
under LeRobot's own `lerobot-record` (which builds robot and teleoperator separately) it finds
the connected sim robot by id. A new policy episode starts whenever the robot starts a new
episode (a scene reset).
"""

from __future__ import annotations

import numpy as np

from val_lerobot.errors import UserError
from val_lerobot.teleoperators.base import DeltaTeleoperator
from val_lerobot.teleoperators.events import EpisodeEvent
from val_lerobot.teleoperators.scripted.config_scripted import ScriptedTeleopConfig
from val_lerobot.teleoperators.scripted.policies import PLAY, RANDOM, check_policy_name, make_scripted_policy, task_label


class ScriptedTeleop(DeltaTeleoperator):
    """A LeRobot Teleoperator whose "operator" is a scripted policy in the simulator."""

    config_class = ScriptedTeleopConfig
    name = "val_scripted"

    def __init__(self, config: ScriptedTeleopConfig, robot=None) -> None:
        super().__init__(config)
        self._robot = robot
        self._policy = None
        self._policy_episode: int | None = None
        self._ended = False

    @property
    def task(self) -> str:
        """Task string of the episodes this teleoperator records ("play", "expert:<task>", "random")."""
        return task_label(self.config.policy)

    def supports_scene(self, info: dict) -> bool:
        """Whether this policy can act in the scene of a reset `info` (an expert needs its task possible)."""
        return self.config.policy in (PLAY, RANDOM) or self.config.policy in info.get("tasks", ())

    def attach(self, robot) -> None:
        """Drive this sim robot (instead of looking one up among the connected ones)."""
        self._robot = robot
        self._policy_episode = None

    def _connect(self) -> None:
        check_policy_name(self.config.policy)
        if self._robot is None:
            from val_lerobot.sim.live import find_live_robot

            self._robot = find_live_robot(self.config.robot_id)
        if self._robot is None or not hasattr(self._robot, "env"):
            raise UserError(
                "the scripted teleoperator (teleop.type=val_scripted) needs a connected val_sim_sawyer robot "
                "in the same process: it reads the simulator's privileged state (use robot.type=val_sim_sawyer)"
            )

    def _disconnect(self) -> None:
        self._policy = None
        self._policy_episode = None

    def _read_action(self) -> np.ndarray:
        robot = self._robot
        if not robot.is_connected:
            raise UserError("the val_sim_sawyer robot driven by the scripted teleoperator is not connected")
        obs, info = robot.env_observation, robot.env_info
        if self._policy_episode != robot.episode_index:
            self._policy = make_scripted_policy(
                self.config.policy, robot.env, self.config.seed + robot.episode_index, self.config.noise
            )
            self._policy.reset(obs, info)
            self._policy_episode = robot.episode_index
            self._ended = False
        action = np.asarray(self._policy.act(obs, info), dtype=np.float32)
        if self.config.end_when_finished and getattr(self._policy, "finished", False) and not self._ended:
            self._ended = True
            self._emit(EpisodeEvent.END_EPISODE)
        return action
