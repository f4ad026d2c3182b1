"""Phase 5: success on expert goal images in the practised scenes and in other held-out scenes.

Each checkpoint the run produced (after offline, after online) is evaluated on the same goals;
success is the task predicate of the simulator state, never the learner's latent distance.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np

from val_lerobot.errors import UserError
from val_lerobot.eval.goals import afforded_tasks, captured_goal_set, goals_per_scene, load_goals, save_goals, scenes_affording
from val_lerobot.eval.success import predicate_judge, results_table, run_goals, summarize
from val_lerobot.policies import load_pretrained
from val_lerobot.recipes.phases.common import Artifacts, latent_space
from val_lerobot.recipes.phases.offline import reward_epsilon
from val_lerobot.recipes.config import RecipeConfig
from val_lerobot.envs import make_env, make_sim_env
from val_lerobot.recipes.run import Run
from val_lerobot.rl.agent import GoalReachingAgent
from val_lerobot.rl.reward import stop_within
from val_lerobot.robots.robot_env import HumanPrompt

log = logging.getLogger(__name__)


OTHER_SCENE_TRIES = 1000
"""Held-out seeds looked at, from the first, to find the other evaluation scenes that afford evaluate.tasks."""


def evaluation_scenes(cfg: RecipeConfig, env=None) -> dict[str, list[int]]:
    """'practised': the online scenes (or the given ones); 'other': held-out scenes never practised in.

    The other scenes are consecutive held-out seeds from one that depends on the run's seed; in the sim,
    with evaluate.tasks named, only those that afford every one of them (`env`, a sim env, resets into
    each candidate), so that any seed's run evaluates every task it names in every group.
    """
    from val_lerobot.sim.splits import HELDOUT_SEEDS

    e, practised = cfg.evaluate, list(cfg.evaluate.scene_seeds or cfg.online.scene_seeds)
    bad = [s for s in practised if s not in HELDOUT_SEEDS]
    if bad:
        raise UserError(f"evaluation scenes {bad} are not held-out seeds ({HELDOUT_SEEDS.start}..{HELDOUT_SEEDS.stop - 1})")
    wanted = e.tasks if cfg.env == "sim" and e.other_scenes else []
    if wanted and env is None:
        raise ValueError("evaluation_scenes needs a sim env to choose other scenes that afford evaluate.tasks")
    first = HELDOUT_SEEDS.start + 500_000 + cfg.seed * 1000  # far from the practised seeds
    candidates = (s for s in range(first, first + OTHER_SCENE_TRIES) if s not in practised)
    others = scenes_affording(env, wanted, candidates, e.other_scenes)
    if len(others) < e.other_scenes:
        raise UserError(f"evaluate.other_scenes={e.other_scenes}: only {len(others)} of the {OTHER_SCENE_TRIES} "
                        f"held-out scenes from {first} afford every one of evaluate.tasks ({', '.join(e.tasks)}); "
                        "ask for fewer other scenes or fewer tasks")
    return {"practised": practised, "other": others}


def check_evaluation_tasks(cfg: RecipeConfig) -> None:
    """Before any phase runs, so that a long run does not fail only when it reaches evaluation (nor
    pin a wrong path in its config.yaml): the captured goal images named by evaluate.goal_images are
    there, and every task named in evaluate.tasks is possible in some scene of each evaluation
    group (sim)."""
    if "evaluate" in cfg.skip:
        return
    goals = cfg.evaluate.goal_images
    from val_lerobot.record.goals import GOALS_DIR

    if goals is not None and not (Path(goals).expanduser() / GOALS_DIR).is_dir():
        raise UserError(f"evaluate.goal_images={goals}: no {GOALS_DIR}/ folder there; expected a dataset "
                        "recorded with `val-record ... goal_image=true`")
    if cfg.env != "sim" or not cfg.evaluate.tasks:
        return
    env = make_sim_env(cfg.data.image_size)
    try:
        groups = {g: scenes for g, scenes in evaluation_scenes(cfg, env).items() if scenes}
        possible = {g: afforded_tasks(env, scenes) for g, scenes in groups.items()}
    finally:
        env.close()
    for group, tasks in possible.items():
        missing = [t for t in cfg.evaluate.tasks if t not in tasks]
        if missing:
            which = "evaluate.scene_seeds (default: online.scene_seeds)" if group == "practised" else "evaluate.other_scenes"
            raise UserError(
                f"evaluate.tasks: {', '.join(missing)} is possible in none of the {group} evaluation scenes "
                f"{groups[group]} (they afford {', '.join(sorted(tasks)) or 'nothing'}); choose other scenes with "
                f"{which}, or drop the task"
            )


def sim_goals(run: Run, env, out) -> tuple[dict[str, list[int]], dict[str, list]]:
    """Expert goal images per scene group (made once, then read back from goals_<group>.npz)."""
    e = run.cfg.evaluate
    groups = evaluation_scenes(run.cfg, env)
    goals = {}
    for group, scenes in groups.items():
        if not scenes:
            continue
        path = out / f"goals_{group}.npz"
        if path.is_file():
            goals[group] = load_goals(path)
        else:
            goals[group] = goals_per_scene(env, scenes, e.episodes_per_task, e.tasks or None, seed=run.cfg.seed,
                                           goal_frame=e.goal_frame, noise=e.goal_noise)
            if not goals[group]:
                log.warning("no expert goal could be made in the %s scenes %s; that group is not evaluated", group, scenes)
                del goals[group]
                continue
            save_goals(path, goals[group])
    return groups, goals


def practised_goals(run: Run, env) -> list:
    """The practised scenes' expert goals (the same file the evaluate phase reads), made if missing."""
    out = run.phase_dir("evaluate")
    path = out / "goals_practised.npz"
    if path.is_file():
        return load_goals(path)
    e = run.cfg.evaluate
    goals = goals_per_scene(env, evaluation_scenes(run.cfg, env)["practised"], e.episodes_per_task, e.tasks or None,
                            seed=run.cfg.seed, goal_frame=e.goal_frame, noise=e.goal_noise)
    if goals:
        save_goals(path, goals)
    return goals


def goal_agent(policy, space, goal, stop_within: float | None = None, keep_going: bool = True) -> GoalReachingAgent:
    """The deterministic agent that evaluates `policy` on one goal image in latent `space`. With
    `stop_within`, its own stop is the first frame within that distance of the goal's latent: in the sim
    (`keep_going`) it acts on to the horizon and the episode is scored at both; on a robot it stops there."""
    return GoalReachingAgent(policy, space, goal_image=goal.image, deterministic=True, stop_within=stop_within,
                             keep_going=keep_going)


def success_on(env, policy, space, goals: list, episode_steps: int, desc: str, stop_within: float | None = None,
               start_noise: float = 0.0) -> dict:
    """Deterministic success of `policy` on `goals`, per task (summarize's format)."""
    return summarize(run_goals(env, lambda g: goal_agent(policy, space, g, stop_within), goals, episode_steps,
                               desc=desc, start_noise=start_noise))


def stop_distance(run: Run, art: Artifacts) -> float | None:
    """evaluate.stop_at_goal in latent units (x the run's reward eps), or None for fixed-length episodes."""
    factor = run.cfg.evaluate.stop_at_goal
    return stop_within(factor, reward_epsilon(run, art)) if factor > 0 else None


def robot_goals(run: Run) -> tuple[dict[str, list[int]], dict[str, list]]:
    """Goal images captured on the robot (evaluate.goal_images), each repeated evaluate.repeats times."""
    e = run.cfg.evaluate
    if e.goal_images is None:
        raise UserError(
            "env=real evaluates on goal images captured on the robot: give evaluate.goal_images=<dataset "
            "recorded with `val-record ... goal_image=true`>, or skip=evaluate"
        )
    goals = captured_goal_set(e.goal_images, run.cfg.data.image_size, e.tasks, e.repeats)
    return {"practised": [run.cfg.real.scene_seed]}, {"practised": goals}


EPISODES_KEPT_PER_TASK = 1
"""Evaluation episodes per (policy, scene group, task) written to evaluate/episodes.rrd."""


def _keeper(kept: list, label: str):
    """on_episode hook: keep the first EPISODES_KEPT_PER_TASK episodes of each task as EpisodeViews."""
    from val_lerobot.constants import ACTION, ACTION_NAMES, CONTROL_HZ, OBS_STATE, STATE_NAMES
    from val_lerobot.viz.episode import EpisodeView

    counts: dict[str, int] = {}

    def keep(goal, ep, success: bool) -> None:
        if counts.get(goal.task, 0) >= EPISODES_KEPT_PER_TASK:
            return
        counts[goal.task] = counts.get(goal.task, 0) + 1
        actions = np.zeros((ep.num_steps + 1, ep.actions.shape[1]), np.float32)
        actions[:-1] = ep.actions
        goal_frames = np.repeat(np.asarray(goal.image)[None], ep.num_steps + 1, axis=0)
        kept.append(EpisodeView(
            index=len(kept), fps=CONTROL_HZ, task=f"{label} {goal.task}: {'success' if success else 'failure'}",
            images={"front": ep.images, "goal": goal_frames},
            vectors={OBS_STATE: ep.states.astype(np.float32), ACTION: actions},
            names={OBS_STATE: list(STATE_NAMES), ACTION: list(ACTION_NAMES)}, scene_seed=goal.scene_seed))

    return keep


def phase_evaluate(run: Run, art: Artifacts) -> dict[str, Any]:
    e = run.cfg.evaluate
    out = run.phase_dir("evaluate")
    space = latent_space(run, art)
    checkpoints = {p: run.done(p)["model"] for p in e.checkpoints if p not in run.cfg.skip and run.done(p)}
    if not checkpoints:
        raise UserError("nothing to evaluate: neither the offline nor the online phase produced a policy")
    real = run.cfg.env == "real"
    stop_within = stop_distance(run, art)
    if stop_within is not None:
        log.info("evaluate: the agent's own stop is the first frame within %.3f (%g x eps) of its goal's latent%s",
                 stop_within, e.stop_at_goal, "" if real else "; scored there and at the horizon")
    kept: list = []
    if real:
        groups, goals = robot_goals(run)  # checked before the robot is connected
    env = make_env(run)
    try:
        judge = predicate_judge
        if real:
            judge = HumanPrompt().judge_goal
        else:
            groups, goals = sim_goals(run, env, out)
        results: dict[str, Any] = {"scenes": groups, "episodes_per_task": e.episodes_per_task, "policies": {},
                                   "stop_at_goal": e.stop_at_goal, "stop_within": stop_within,
                                   "start_noise": run.cfg.sim.start_noise,
                                   "judged_by": "operator" if real else "simulator predicates"}
        for phase, model_dir in checkpoints.items():
            policy = load_pretrained(model_dir, "val_awac").to(run.device)
            policy.eval()

            def make_agent(goal, policy=policy):
                return goal_agent(policy, space, goal, stop_within, keep_going=not real)

            per_group = {}
            for group, gs in goals.items():
                keep = _keeper(kept, f"{phase}/{group}")
                res = run_goals(env, make_agent, gs, e.episode_steps, desc=f"evaluate {phase} / {group}", judge=judge,
                                on_episode=keep, start_noise=run.cfg.sim.start_noise)
                per_group[group] = {"summary": summarize(res), "episodes": results_table(res)}
                log.info("evaluate %s / %s: %s", phase, group,
                         {t: round(v["success_rate"], 3) for t, v in per_group[group]["summary"].items()})
            results["policies"][phase] = per_group
    finally:
        env.close()
    if kept:
        from val_lerobot.viz.rerun_log import log_episodes

        log_episodes(kept, app_id=f"val_lerobot/{run.cfg.name}/evaluate", rrd_path=out / "episodes.rrd")
    path = out / "results.json"
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(results, indent=2))
    tmp.replace(path)
    return {"results": str(path), "summary": {p: {g: v["summary"] for g, v in r.items()} for p, r in results["policies"].items()}}
