"""Goal images for evaluation: the last frame of a scripted expert's successful trajectory.

The learner sees only the goal image; the goal's simulator state is kept to judge success.
Where the expert's hand is in that frame is a choice (`goal_frame`):
  - "at_object" (default): the hand stays where the task left it, risen above the drawer,
    button or object, as in the paper's goal images;
  - "home": the expert's own ending (make_expert's default): it first returns the open hand to
    the reset pose (lift_object keeps holding the object up), so that the goal differs
    from the scene's first image only by the task's effect. On a latent whose distances are
    dominated by the arm such a goal lies within the reward's eps of the first frame, and
    "doing nothing" reaches it (lab/notes/headline-history.md, headline benchmark).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, get_args

import numpy as np
from tqdm.auto import tqdm

from val_lerobot.errors import ArgsError, UserError

log = logging.getLogger(__name__)

GoalFrame = Literal["at_object", "home"]
"""Where the expert's hand is in a goal image (module docstring)."""
GOAL_FRAMES: tuple[str, ...] = get_args(GoalFrame)


@dataclass(frozen=True)
class Goal:
    """One evaluation task instance."""

    task: str
    scene_seed: int
    expert_seed: int
    image: np.ndarray
    """uint8 (H, W, 3): what the learner is shown."""
    env_state: np.ndarray
    """float32 (N,): what success is judged against (never shown to the learner)."""
    robot_state: np.ndarray | None = None
    """float32 (4,): the robot state (ee xyz, gripper) of the goal frame, for analysis (never shown to
    the learner); None for captured goals."""


def scene_tasks(env, scene_seed: int) -> list[str]:
    """Tasks possible in a scene (from the env's reset info)."""
    _, info = env.reset(options={"scene_seed": int(scene_seed)})
    return list(info["tasks"])


def scenes_affording(env, tasks, candidates, count: int) -> list[int]:
    """The first `count` scene seeds of `candidates` (in order) whose reset affords every one of `tasks`;
    fewer if the candidates run out. With no tasks, the first `count` candidates (no reset)."""
    found: list[int] = []
    for seed in candidates:
        if len(found) == count:
            break
        if not tasks or set(tasks) <= set(scene_tasks(env, seed)):
            found.append(int(seed))
    return found


def afforded_tasks(env, scene_seeds) -> set[str]:
    """The tasks possible in at least one of `scene_seeds` (one reset each)."""
    return set().union(*(scene_tasks(env, s) for s in scene_seeds))


def expert_park(goal_frame: GoalFrame) -> bool | None:
    """run_expert's `park` for a goal frame: None (the expert's own ending, hand home) or False (the hand
    left at the object); UserError for a name not in GOAL_FRAMES."""
    if goal_frame not in GOAL_FRAMES:
        raise UserError(f"goal_frame={goal_frame!r}; expected one of: {', '.join(GOAL_FRAMES)}")
    return None if goal_frame == "home" else False


def make_goals(
    env,
    scene_seeds: list[int],
    per_task: int,
    tasks: list[str] | None = None,
    seed: int = 0,
    max_tries_per_goal: int = 3,
    goal_frame: GoalFrame = "at_object",
    noise: float = 0.0,
) -> list[Goal]:
    """`per_task` goals for each task, spread round-robin over the scenes that afford it.

    Expert seeds vary across repeats of a (scene, task), so repeated goals differ slightly where the
    expert is noisy. An expert run that fails its own predicate is retried with the next seed; a
    task whose expert keeps failing is left out (with a warning), since it has no goal image.
    `goal_frame` is one of GOAL_FRAMES. `noise` > 0: the expert's translation actions get Gaussian noise of
    that std (action units, as play's), so the goals of one (scene, task) are distinct outcomes, not one
    image repeated.
    """
    from val_lerobot.sim.experts import run_expert

    park = expert_park(goal_frame)

    affordances = {s: scene_tasks(env, s) for s in scene_seeds}
    wanted = sorted({t for ts in affordances.values() for t in ts} if not tasks else set(tasks))
    goals: list[Goal] = []
    bar = tqdm(total=per_task * len(wanted), desc="expert goal images", leave=False)
    for task in wanted:
        scenes = [s for s in scene_seeds if task in affordances[s]]
        if not scenes:
            raise UserError(
                f"no evaluation scene affords task '{task}' (scenes {scene_seeds[:5]}...); "
                "add scenes or drop the task"
            )
        made, attempt = 0, 0
        while made < per_task:
            scene = scenes[attempt % len(scenes)]
            expert_seed = seed + attempt // len(scenes)
            attempt += 1
            if attempt > per_task * max_tries_per_goal * len(scenes):
                log.warning("the '%s' expert kept failing in scenes %s: task left out of the evaluation", task, scenes)
                goals = [g for g in goals if g.task != task]
                bar.update(per_task - made)
                break
            run = run_expert(env, task, scene, expert_seed, noise=noise, park=park)
            if not run.success:
                continue
            final = run.episode.final_observation
            from val_lerobot.constants import ENV_OBS_ENV_STATE, ENV_OBS_IMAGE, ENV_OBS_STATE

            goals.append(Goal(task, scene, expert_seed, np.asarray(final[ENV_OBS_IMAGE]), np.asarray(final[ENV_OBS_ENV_STATE]),
                              np.asarray(final[ENV_OBS_STATE])))
            made += 1
            bar.update(1)
    bar.close()
    return goals


def goals_per_scene(env, scene_seeds: list[int], per_task: int, tasks: list[str] | None = None, seed: int = 0,
                    goal_frame: GoalFrame = "at_object", noise: float = 0.0) -> list[Goal]:
    """`per_task` goals for each task in each scene that affords it (make_goals scene by scene), so a
    scene's goals are the same whichever other scenes are evaluated beside it. UserError when a task
    named in `tasks` is afforded by none of the scenes."""
    affordances = {s: scene_tasks(env, s) for s in scene_seeds}
    if tasks:
        missing = [t for t in tasks if not any(t in ts for ts in affordances.values())]
        if missing:
            raise UserError(f"no evaluation scene affords task(s) {', '.join(missing)} (scenes {scene_seeds[:5]}...); "
                            "add scenes or drop the task")
    goals: list[Goal] = []
    for s, afforded in affordances.items():
        wanted = [t for t in afforded if not tasks or t in tasks]
        if wanted:
            goals += make_goals(env, [s], per_task, wanted, seed=seed, goal_frame=goal_frame, noise=noise)
    return goals


def save_goals(path: Path, goals: list[Goal]) -> None:
    path = Path(path)
    tmp = path.with_name(path.stem + ".tmp.npz")
    np.savez_compressed(
        tmp,
        task=np.array([g.task for g in goals]),
        scene_seed=np.array([g.scene_seed for g in goals], dtype=np.int64),
        expert_seed=np.array([g.expert_seed for g in goals], dtype=np.int64),
        image=np.stack([g.image for g in goals]),
        env_state=np.stack([g.env_state for g in goals]),
        **({"robot_state": np.stack([g.robot_state for g in goals])}
           if all(g.robot_state is not None for g in goals) else {}),
    )
    tmp.replace(path)


def load_goals(path: Path) -> list[Goal]:
    with np.load(path, allow_pickle=False) as f:
        robot = f["robot_state"] if "robot_state" in f.files else [None] * len(f["task"])  # older files: none
        return [
            Goal(str(t), int(s), int(e), i, st, r)
            for t, s, e, i, st, r in zip(f["task"], f["scene_seed"], f["expert_seed"], f["image"], f["env_state"], robot)
        ]


def captured_goal_set(root: Path, image_size: int, tasks: list[str] | None = None, repeats: int = 1) -> list[Goal]:
    """The evaluation goals of a robot: captured goals (of `tasks` only, if given), each `repeats` times."""
    goals = [g for g in load_captured_goals(root, image_size) if not tasks or g.task in tasks]
    return [g for g in goals for _ in range(repeats)]


def load_captured_goals(root: Path, image_size: int, camera: str | None = None) -> list[Goal]:
    """Goal images captured on a robot by `val-record goal_image=true`: `<root>/goals/episode_*.json`
    with their PNGs. No simulator state comes with them (`env_state` is empty): success on a real
    robot is judged by the operator. The task is the recorded episode's task string."""
    import json

    from PIL import Image

    from val_lerobot.constants import CAMERA
    from val_lerobot.record.goals import GOALS_DIR

    camera = camera or CAMERA
    folder = Path(root) / GOALS_DIR
    metas = sorted(folder.glob("episode_*.json"))
    if not metas:
        raise UserError(
            f"no captured goal images in {folder} (expected goals/episode_<i>.json and .{camera}.png, "
            "written by `val-record ... goal_image=true`)"
        )
    goals = []
    for meta_path in metas:
        meta = json.loads(meta_path.read_text())
        png = folder / f"{meta_path.stem}.{camera}.png"
        if not png.is_file():
            raise UserError(f"{meta_path} has no image of camera '{camera}' ({png.name} missing)")
        image = np.asarray(Image.open(png).convert("RGB"))
        if image.shape != (image_size, image_size, 3):
            raise UserError(f"goal image {png} is {image.shape[1]}x{image.shape[0]}; the models read {image_size}x{image_size}")
        goals.append(Goal(str(meta.get("task") or "goal"), int(meta.get("scene_seed") or 0),
                          int(meta.get("episode_index", 0)), image, np.zeros(0, dtype=np.float32)))
    return goals


def check_task_names(key: str, names: list[str]) -> None:
    """ArgsError naming the unknown ones and the known tasks, unless every name in `names` is a sim task."""
    from val_lerobot.sim.tasks import TASKS

    unknown = [t for t in names if t not in TASKS]
    if unknown:
        raise ArgsError(f"{key}: unknown task(s) {', '.join(repr(t) for t in unknown)}; "
                        f"the tasks are {', '.join(TASKS)}")
