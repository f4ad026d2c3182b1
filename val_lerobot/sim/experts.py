"""Per-task scripted experts on ground-truth state: they make goal images and expert data.

`make_expert(task, env, seed)` returns a policy (the rollout protocol: `reset(obs, info)`, then
`act(obs, info)` once per step) that carries out one task of `sim/tasks.py` by reading
`env.unwrapped.privileged()`. Each expert finishes its script well inside
EXPERT_EPISODE_STEPS, returns the open hand to the reset pose (except lift_object, which keeps
the object up) and then holds still, so the last frame of its episode is a clean goal image.
`expert_goal(env, task, scene_seed, seed)` rolls one out and returns that frame, the final
environment state and whether the task's predicate holds there.

Experts exist to specify tasks (goal images for evaluation) and to make prior data; no
learner ever sees their privileged inputs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from val_lerobot.constants import ENV_OBS_ENV_STATE, ENV_OBS_IMAGE
from val_lerobot.errors import ArgsError, UserError
from val_lerobot.rollout import Episode, rollout
from val_lerobot.sim.scene import DRAWER_TRAVEL, EE_HOME
from val_lerobot.sim.skills import GRIP_OPEN, Skill, SkillParams, SkillRunner, drawer_drop_point
from val_lerobot.sim.tasks import DRAWER_OPEN, TASK_NAMES, TASKS

EXPERT_EPISODE_STEPS = 75
"""Steps of an expert episode (the scripts finish sooner and then hold still)."""
LIFT_TARGET_Z = 0.24
"""End-effector height at which lift_object holds the object (its bottom well above LIFT_HEIGHT)."""
PLACE_DRAWER_MIN_OPENING = 0.105
"""place_in_drawer first pulls the handle drawer out to full travel if it is open less than this
(a half-open drawer leaves too little floor outside the cabinet for the object)."""


class ScriptedPolicy:
    """Runs a skill script (a generator of actions) and holds still once it has ended.

    Args:
        env: the env the policy acts in (its `unwrapped.privileged()` is read every step).
        seed: seeds the policy's random generator; reset() re-seeds it, so every episode of the
            same policy in the same scene is identical.
        noise: std of Gaussian noise on the translation actions (action units).
        park: override the class's `park` (None keeps it).
    """

    def __init__(self, env, seed: int = 0, noise: float = 0.0, park: bool | None = None):
        self.env = env
        self.seed = int(seed)
        self.noise = float(noise)
        if park is not None:
            self.park = bool(park)
        self.runner: SkillRunner | None = None
        self._script: Skill | None = None
        self.finished = False
        """The script has ended (the policy now holds still)."""
        self.script_ok: bool | None = None
        """What the script returned (its own view of whether it reached its end condition)."""
        self.steps_to_finish: int | None = None
        """Steps the script took (None while running)."""
        self._t = 0

    park: bool = True
    """After the task, return the open hand to the reset pose, so that the last frame differs from
    the first by the task's effect and the arm hides nothing (lift_object keeps holding). The
    evaluation's goal images are taken without parking by default (eval/goals.py, `goal_frame`)."""

    def script(self, r: SkillRunner) -> Skill:  # pragma: no cover - overridden
        raise NotImplementedError

    def _script_then_park(self, r: SkillRunner) -> Skill:
        ok = yield from self.script(r)
        if self.park:
            # every script ends risen to travel height, so the straight line home is clear
            yield from r.move_to(EE_HOME, GRIP_OPEN, tol=0.01, max_steps=10)
        return ok

    def reset(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> None:
        rng = np.random.default_rng(np.random.SeedSequence([0xE4BE27, self.seed]))
        self.runner = SkillRunner(self.env, rng, SkillParams(noise=self.noise))
        self._script = self._script_then_park(self.runner)
        self.finished, self.script_ok, self.steps_to_finish, self._t = False, None, None, 0

    def act(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        if self.runner is None:
            raise RuntimeError("call reset(obs, info) before act()")
        self._t += 1
        if not self.finished:
            try:
                return next(self._script)
            except StopIteration as stop:
                self.finished, self.script_ok, self.steps_to_finish = True, bool(stop.value), self._t - 1
        return self.runner.still()


class OpenDrawerExpert(ScriptedPolicy):
    """Pull the handle drawer out to (nearly) full travel."""

    def script(self, r):
        opening = DRAWER_TRAVEL - float(r.rng.uniform(0.0, 0.01))
        return (yield from r.open_drawer(opening))


class CloseDrawerExpert(ScriptedPolicy):
    """Push the (open) handle drawer shut by its handle bar."""

    def script(self, r):
        return (yield from r.close_drawer(0.0))


class PressButtonExpert(ScriptedPolicy):
    """Press the button until it latches (it opens the button drawer, which press_button needs)."""

    def script(self, r):
        return (yield from r.press_button())


class LiftObjectExpert(ScriptedPolicy):
    """Grasp the object and hold it up in the air where it was picked."""

    park = False

    def script(self, r):
        ok = yield from r.pick(lift_z=LIFT_TARGET_Z)
        return ok


class PlaceInBoxExpert(ScriptedPolicy):
    """Pick the object and put it down inside the box."""

    def script(self, r):
        if not (yield from r.pick()):
            return False
        jitter = r.rng.uniform(-0.01, 0.01, size=2)
        yield from r.place_at(lambda q: r.box_point(q, jitter))
        return True


def _open_drawer_name(p) -> str | None:
    """The open drawer to put the object in: the one open wider (the handle drawer on ties)."""
    open_drawers = [
        (getattr(p, f"{name}_opening"), -k, name)
        for k, name in enumerate(("handle_drawer", "button_drawer"))
        if getattr(p, f"{name}_present") and getattr(p, f"{name}_opening") >= DRAWER_OPEN
    ]
    return max(open_drawers)[2] if open_drawers else None


class PlaceInDrawerExpert(ScriptedPolicy):
    """Pick the object and put it into an open drawer (pulling a half-open handle drawer out first)."""

    def script(self, r):
        drawer = _open_drawer_name(r.priv())
        if drawer is None:
            return False
        if drawer == "handle_drawer" and r.priv().handle_drawer_opening < PLACE_DRAWER_MIN_OPENING:
            yield from r.open_drawer(DRAWER_TRAVEL)
        if not (yield from r.pick()):
            return False
        yield from r.place_at(lambda q: drawer_drop_point(q, drawer), release_height=0.035)
        return True


EXPERTS: dict[str, type[ScriptedPolicy]] = {
    "open_drawer": OpenDrawerExpert,
    "close_drawer": CloseDrawerExpert,
    "press_button": PressButtonExpert,
    "lift_object": LiftObjectExpert,
    "place_in_box": PlaceInBoxExpert,
    "place_in_drawer": PlaceInDrawerExpert,
}
"""The expert class of every task in `tasks.TASKS`."""

assert set(EXPERTS) == set(TASK_NAMES), "every task needs an expert"


def make_expert(task: str, env, seed: int = 0, noise: float = 0.0, park: bool | None = None) -> ScriptedPolicy:
    """The scripted expert of `task` acting in `env` (ArgsError for an unknown task name).

    `park` overrides whether the hand returns home after the task (None: the expert's default,
    home for every task but lift_object)."""
    if task not in EXPERTS:
        raise ArgsError(f"unknown task {task!r}; expected one of: {', '.join(TASK_NAMES)}")
    return EXPERTS[task](env, seed=seed, noise=noise, park=park)


@dataclass
class ExpertRun:
    """One expert episode and its outcome."""

    episode: Episode
    """The rollout (T+1 observations, T actions)."""
    success: bool
    """The task's predicate on the final environment state, that state being its own goal."""
    steps_to_finish: int | None
    """Control steps the script took before holding still (None: it never finished)."""


def run_expert(
    env, task: str, scene_seed: int, seed: int = 0, noise: float = 0.0, max_steps: int = EXPERT_EPISODE_STEPS,
    park: bool | None = None,
) -> ExpertRun:
    """Roll out the expert of `task` in scene `scene_seed` through the shared rollout loop.

    UserError if the task is not possible in that scene (only the tasks listed in the reset
    info's "tasks" are). `park`: as in make_expert.
    """
    policy = make_expert(task, env, seed, noise, park)
    episode = rollout(env, _RequirePossible(policy, task), max_steps, scene_seed)
    final_state = np.asarray(episode.env_states[-1])
    return ExpertRun(episode, task_success(task, final_state), policy.steps_to_finish)


def expert_goal(env, task: str, scene_seed: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, bool]:
    """Roll out the expert of `task` in scene `scene_seed`: (goal image, goal env state, success).

    The goal image is the episode's last frame (uint8 HxWx3), taken after the expert has held
    still; the goal state is the final environment state; success says whether the task's
    predicate holds there. UserError if the task is not possible in that scene.
    """
    run = run_expert(env, task, scene_seed, seed)
    final = run.episode.final_observation
    return np.asarray(final[ENV_OBS_IMAGE]), np.asarray(final[ENV_OBS_ENV_STATE]), run.success


def task_success(task: str, final_env_state: np.ndarray) -> bool:
    """Did an expert achieve its task? The task's predicate with the final state as its own goal
    (an expert's intended goal is "the task's condition holds": the drawer open, the object in
    the box, ...; the goal image then pins down the exact opening or position)."""
    s = np.asarray(final_env_state)
    return bool(TASKS[task].success(s, s))


class _RequirePossible:
    """Wraps a policy to refuse a task the scene does not afford (checked at reset)."""

    def __init__(self, policy: ScriptedPolicy, task: str):
        self.policy, self.task = policy, task

    def reset(self, obs, info):
        if self.task not in info["tasks"]:
            raise UserError(
                f"task {self.task!r} is not possible in scene {info['scene_seed']}; "
                f"possible there: {', '.join(info['tasks']) or 'none'}"
            )
        self.policy.reset(obs, info)

    def act(self, obs, info):
        return self.policy.act(obs, info)
