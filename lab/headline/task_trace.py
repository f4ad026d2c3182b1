"""Where a goal-conditioned policy's hand goes on a task's goals, against where the expert's went.

    .venv/bin/python lab/headline/task_trace.py --vqvae runs/hl19/models/vqvae/represent/model \\
        --policy runs/hl19/offline/val-seed0/offline/model --task press_button --scenes 1000000,1000005 \\
        --episodes 20 --start-noise 0.03 --stop-at-goal 1 --json lab/headline/results/task-trace.json

For the item a task is about (press_button: the button; lift_object: the object; open_drawer: the
handle drawer's handle), per episode: the hand's closest horizontal approach to the item, its height
there, and its final distance to the expert goal frame's hand position; the item's final state
(button latch, object height, drawer opening; its largest value over the episode too) and whether the agent stopped. It answers "does the
policy go to the item and fail to work it, or not go there at all" from the simulator's ground truth,
which the learner never sees. Same goals and starts as start_sweep.py and the evaluate phase.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ITEM = {"press_button": ("button_x", "button_y", "button_pressed"),
        "lift_object": ("object_x", "object_y", "object_z"),
        "open_drawer": ("handle_drawer_x", "handle_drawer_y", "handle_drawer_opening")}
"""Per task: the env_state names of the item's x, y and of the quantity the task changes."""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vqvae", required=True)
    ap.add_argument("--policy", required=True, help="a val_awac checkpoint")
    ap.add_argument("--task", default="press_button", choices=sorted(ITEM))
    ap.add_argument("--scenes", required=True, help="comma-separated held-out scene seeds")
    ap.add_argument("--episodes", type=int, default=20, help="goals per scene")
    ap.add_argument("--start-noise", type=float, default=0.03)
    ap.add_argument("--stop-at-goal", type=float, default=1.0)
    ap.add_argument("--episode-steps", type=int, default=65)
    ap.add_argument("--seed", type=int, default=0, help="seed of the expert goal trajectories")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()

    import torch

    from val_lerobot.eval.goals import make_goals
    from val_lerobot.eval.success import run_goals
    from val_lerobot.envs import make_sim_env
    from val_lerobot.policies import load_pretrained
    from val_lerobot.recipes.phases.evaluate import goal_agent
    from val_lerobot.rl.latent_space import VQLatents
    from val_lerobot.sim.state import ENV_STATE_NAMES

    torch.set_num_threads(1)
    idx = {n: i for i, n in enumerate(ENV_STATE_NAMES)}
    ix, iy, iq = (idx[n] for n in ITEM[args.task])
    space = VQLatents(load_pretrained(args.vqvae, "val_vqvae"))
    policy = load_pretrained(args.policy, "val_awac").eval()
    stop = args.stop_at_goal * policy.config.goal_epsilon if args.stop_at_goal > 0 else None
    env = make_sim_env(48)
    rows, t0 = [], time.perf_counter()

    def trace(goal, ep, ok):
        hand, s = ep.states[:, :3], ep.env_states
        item = s[0, [ix, iy]]
        d_xy = np.linalg.norm(hand[:, :2] - item, axis=1)
        t = int(d_xy.argmin())
        rows.append({"scene": goal.scene_seed, "success": bool(ok), "stopped": bool(ep.stopped), "steps": ep.num_steps,
                     "closest_xy_m": float(d_xy[t]), "hand_z_there_m": float(hand[t, 2]),
                     "min_hand_z_m": float(hand[:, 2].min()),
                     "final_to_goal_hand_m": float(np.linalg.norm(hand[-1] - goal.robot_state[:3])),
                     "goal_hand_to_item_xy_m": float(np.linalg.norm(goal.robot_state[:2] - item)),
                     "goal_hand_z_m": float(goal.robot_state[2]),
                     "item_start": float(s[0, iq]), "item_max": float(s[:, iq].max()), "item_end": float(s[-1, iq]),
                     "item_goal": float(goal.env_state[iq])})

    try:
        for scene in (int(x) for x in args.scenes.split(",")):
            goals = make_goals(env, [scene], args.episodes, [args.task], seed=args.seed)
            run_goals(env, lambda g: goal_agent(policy, space, g, stop), goals, args.episode_steps,
                      desc=f"{args.task} {scene}", start_noise=args.start_noise, on_episode=trace)
    finally:
        env.close()

    keys = ["closest_xy_m", "hand_z_there_m", "min_hand_z_m", "final_to_goal_hand_m", "goal_hand_to_item_xy_m",
            "goal_hand_z_m", "item_start", "item_max", "item_end", "item_goal"]
    print("| scene | episodes | successes | stopped | " + " | ".join(f"{k} (median)" for k in keys) + " |")
    print("|---|---|---|---|" + "---|" * len(keys))
    for scene in sorted({r["scene"] for r in rows}):
        rs = [r for r in rows if r["scene"] == scene]
        print(f"| {scene} | {len(rs)} | {sum(r['success'] for r in rs)} | {sum(r['stopped'] for r in rs)} | "
              + " | ".join(f"{np.median([r[k] for r in rs]):.3f}" for k in keys) + " |")
    if args.json:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
        args.json.write_text(json.dumps({"commit": commit, "command": " ".join([sys.executable, *sys.argv]),
                                         "task": args.task, "seconds": round(time.perf_counter() - t0, 1),
                                         "episodes": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
