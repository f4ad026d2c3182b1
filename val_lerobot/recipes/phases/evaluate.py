"""Phase 5: success on expert goal images in the practised scenes and in other held-out scenes.

Each checkpoint the run produced (after offline, after online) is evaluated on the same goals;
success is the task predicate of the simulator state, never the learner's latent distance.
"""

from __future__ import annotations

import json
import logging
from typing import Any

from val_lerobot.errors import UserError
from val_lerobot.eval.goals import load_goals, make_goals, save_goals
from val_lerobot.eval.success import results_table, run_goals, summarize
from val_lerobot.recipes.phases.common import Artifacts, load_pretrained, representation
from val_lerobot.recipes.phases.online import make_env
from val_lerobot.recipes.run import Run
from val_lerobot.rl.agent import GoalReachingAgent, images_to_tensor

log = logging.getLogger(__name__)


def evaluation_scenes(run: Run) -> dict[str, list[int]]:
    """'practised': the online scenes (or the given ones); 'other': held-out scenes never practised in."""
    from val_lerobot.sim.splits import HELDOUT_SEEDS

    e, practised = run.cfg.evaluate, list(run.cfg.evaluate.scene_seeds or run.cfg.online.scene_seeds)
    bad = [s for s in practised if s not in HELDOUT_SEEDS]
    if bad:
        raise UserError(f"evaluation scenes {bad} are not held-out seeds ({HELDOUT_SEEDS.start}..{HELDOUT_SEEDS.stop - 1})")
    others, s = [], HELDOUT_SEEDS.start + 500_000 + run.cfg.seed * 1000  # far from the practised seeds
    while len(others) < e.other_scenes:
        if s not in practised:
            others.append(s)
        s += 1
    return {"practised": practised, "other": others}


def phase_evaluate(run: Run, art: Artifacts) -> dict[str, Any]:
    e = run.cfg.evaluate
    out = run.phase_dir("evaluate")
    env = make_env(run)
    vqvae = representation(run, art)
    groups = evaluation_scenes(run)
    goals = {}
    for group, scenes in groups.items():
        if not scenes:
            continue
        path = out / f"goals_{group}.npz"
        if path.is_file():
            goals[group] = load_goals(path)
        else:
            goals[group] = make_goals(env, scenes, e.episodes_per_task, e.tasks or None, seed=run.cfg.seed)
            if not goals[group]:
                log.warning("no expert goal could be made in the %s scenes %s; that group is not evaluated", group, scenes)
                del goals[group]
                continue
            save_goals(path, goals[group])
    checkpoints = {p: run.done(p)["model"] for p in ("offline", "online") if p not in run.cfg.skip and run.done(p)}
    if not checkpoints:
        raise UserError("nothing to evaluate: neither the offline nor the online phase produced a policy")
    results: dict[str, Any] = {"scenes": groups, "episodes_per_task": e.episodes_per_task, "policies": {}}
    for phase, model_dir in checkpoints.items():
        policy = load_pretrained(model_dir, "val_awac")
        policy.eval()

        def make_agent(goal, policy=policy):
            z_g = vqvae.encode(images_to_tensor(goal.image)[None])[0]
            return GoalReachingAgent(policy, vqvae.encode, z_g, deterministic=True)

        per_group = {}
        for group, gs in goals.items():
            res = run_goals(env, make_agent, gs, e.episode_steps, desc=f"evaluate {phase} / {group}")
            per_group[group] = {"summary": summarize(res), "episodes": results_table(res)}
            log.info("evaluate %s / %s: %s", phase, group,
                     {t: round(v["success_rate"], 3) for t, v in per_group[group]["summary"].items()})
        results["policies"][phase] = per_group
    env.close()
    path = out / "results.json"
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(results, indent=2))
    tmp.replace(path)
    return {"results": str(path), "summary": {p: {g: v["summary"] for g, v in r.items()} for p, r in results["policies"].items()}}
