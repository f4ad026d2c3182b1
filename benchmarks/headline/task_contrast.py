"""How far the latent moves when a task's own effect is undone at the goal's hand pose.

    .venv/bin/python benchmarks/headline/task_contrast.py --vqvae runs/hl19/models/vqvae/represent/model \\
        --policy runs/hl20/offline/val-seed0/offline/model --tasks open_drawer,press_button,lift_object \\
        --scenes 4 --goals 5 --json benchmarks/headline/results/task-contrast.json

The agent stops, and the sparse reward pays, when the latent is within eps of the goal image's. If the
goal's effect (the drawer pulled open, the button latched with its drawer driven open, the object lifted)
moves the latent by less than eps, a frame with the hand where the goal has it but without the effect
already counts as reaching the goal: the stop and the reward cannot tell the task done from not done.

For each expert goal (the evaluation's own goal images, `make_goals`'s expert with the hand left at the
object; `--goal-frame home`: the hand returned home) this takes the simulator at the goal frame, puts the task's item back as the scene's reset had
it (handle drawer at its initial opening; button drawer closed and button up; object at its reset pose),
leaves the arm where it is, renders, and reports ||z(goal) - z(undone)|| in units of the reward's eps,
beside the distance from the goal to the episode's first frame (the hand at home, nothing done).
Ground truth used here is never seen by the learner.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np


def undo(env, task: str, reset_qpos: np.ndarray) -> None:
    """Put `task`'s item back where the scene's reset had it, the arm and fingers unmoved."""
    import mujoco

    u, q = env.unwrapped, env.unwrapped.data.qpos
    if task == "open_drawer":
        q[u._hd_q] = reset_qpos[u._hd_q]
    elif task == "press_button":
        if u._bd_q >= 0:  # a scene may have the button without its drawer (then no image shows a press)
            q[u._bd_q] = reset_qpos[u._bd_q]
        q[u._btn_q] = reset_qpos[u._btn_q]
    elif task == "lift_object":
        q[u._obj_q:u._obj_q + 7] = reset_qpos[u._obj_q:u._obj_q + 7]
    else:
        raise SystemExit(f"no undo for task {task!r}: give open_drawer, press_button or lift_object")
    mujoco.mj_kinematics(u.model, u.data)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vqvae", required=True, help="the VQ-VAE whose latent is measured")
    ap.add_argument("--policy", required=True, help="a val_awac checkpoint on that latent: its goal_epsilon is eps")
    ap.add_argument("--tasks", default="open_drawer,press_button,lift_object")
    ap.add_argument("--scenes", type=int, default=4, help="held-out scenes per task (the first that afford it)")
    ap.add_argument("--goals", type=int, default=5, help="expert goals per scene (expert seeds 0..)")
    ap.add_argument("--goal-frame", default="at_object", choices=("at_object", "home"),
                    help="the expert's hand left at the object (the evaluation's goals) or returned home")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()

    import torch

    from val_lerobot.constants import ENV_OBS_IMAGE
    from val_lerobot.eval.goals import expert_park, scene_tasks
    from val_lerobot.recipes.envs import make_sim_env
    from val_lerobot.recipes.phases.common import load_pretrained
    from val_lerobot.rl.agent import images_to_tensor
    from val_lerobot.rl.latent_space import VQLatents
    from val_lerobot.sim.experts import run_expert

    torch.set_num_threads(1)
    space = VQLatents(load_pretrained(args.vqvae, "val_vqvae"))
    eps = load_pretrained(args.policy, "val_awac").config.goal_epsilon
    if not eps:
        raise SystemExit(f"{args.policy} records no goal_epsilon")

    def z(image) -> torch.Tensor:
        with torch.no_grad():
            return space.encode(images_to_tensor(np.asarray(image))[None]).reshape(-1).float()

    env = make_sim_env(48)
    rows, t0 = [], time.perf_counter()
    try:
        for task in args.tasks.split(","):
            scenes, seed = [], 1_000_000
            while len(scenes) < args.scenes and seed < 1_000_500:
                if task in scene_tasks(env, seed):
                    scenes.append(seed)
                seed += 1
            for scene in scenes:
                env.reset(options={"scene_seed": scene})
                reset_qpos = env.unwrapped.data.qpos.copy()
                for expert_seed in range(args.goals):
                    run = run_expert(env, task, scene, expert_seed, park=expert_park(args.goal_frame))
                    if not run.success:
                        continue
                    first, goal = run.episode.images[0], run.episode.final_observation[ENV_OBS_IMAGE]
                    if not np.array_equal(env.unwrapped._renderer.render(env.unwrapped.data), goal):
                        raise SystemExit("the simulator is not at the goal frame after the expert's episode")
                    undo(env, task, reset_qpos)
                    undone = env.unwrapped._renderer.render(env.unwrapped.data)
                    zg = z(goal)
                    rows.append({"task": task, "scene": scene, "expert_seed": expert_seed,
                                 "undone_eps": float((zg - z(undone)).norm() / eps),
                                 "first_frame_eps": float((zg - z(first)).norm() / eps)})
    finally:
        env.close()

    print(f"eps = {eps:.4g} (from {args.policy}); goal frame: {args.goal_frame}\n")
    print("| task | goals | goal vs undone at the same hand pose (eps): median, min-max | below 1 eps | goal vs first frame (eps), median |")
    print("|---|---|---|---|---|")
    summary = {}
    for task in args.tasks.split(","):
        mine = [r for r in rows if r["task"] == task]
        if not mine:
            continue
        u = np.array([r["undone_eps"] for r in mine])
        f = np.array([r["first_frame_eps"] for r in mine])
        summary[task] = {"goals": len(mine), "undone_eps_median": float(np.median(u)), "undone_eps_min": float(u.min()),
                         "undone_eps_max": float(u.max()), "below_1_eps": int((u < 1).sum()),
                         "first_frame_eps_median": float(np.median(f))}
        s = summary[task]
        print(f"| {task} | {len(mine)} | {s['undone_eps_median']:.2f}, {s['undone_eps_min']:.2f}-{s['undone_eps_max']:.2f} "
              f"| {s['below_1_eps']} | {s['first_frame_eps_median']:.2f} |")
    if args.json:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
        args.json.write_text(json.dumps({"commit": commit, "command": " ".join([sys.executable, *sys.argv]),
                                         "eps": eps, "goal_frame": args.goal_frame, "seconds": round(time.perf_counter() - t0, 1),
                                         "summary": summary, "rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
