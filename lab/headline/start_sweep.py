"""Success of goal-conditioned policies per scene as the hand's start moves away from home.

    .venv/bin/python lab/headline/start_sweep.py --vqvae runs/models/vqvae/represent/model \\
        --policy seed0=runs/offline/val-seed0/offline/model --scenes 1000002,1000004 \\
        --noises 0,0.01,0.03 --episodes 50 --stop-at-goal 1 --json lab/headline/results/start-sweep.json

Every reset of the simulator puts the hand at one home pose, so in one scene a deterministic policy
repeats one trajectory and its evaluation episodes differ only by their goal images. This script
evaluates each policy in each scene on the same expert goal images (made once per scene, as the
evaluate phase does), with the hand started at each goal's own offset within +-noise m of home
(`sim.start_noise`, val_lerobot/sim/starts.py). The offsets are the same for every policy, so the
columns compare like with like. Success is the simulator's task predicate.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path


class MeanEnsemble:
    """Policies acting as one: the mean of their actions (deterministic: of their means). Its goal
    threshold is the first member's."""

    def __init__(self, members):
        self.members, self.config = members, members[0].config

    def select_action(self, batch, deterministic: bool = True):
        import torch

        return torch.stack([m.select_action(batch, deterministic=deterministic) for m in self.members]).mean(0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vqvae", default=None, help="the VQ-VAE the policies act on")
    ap.add_argument("--cvae", default=None, help="or the CCRIG CVAE they act on")
    ap.add_argument("--policy", action="append", required=True, metavar="NAME=PATH[+PATH...]",
                    help="a val_awac checkpoint; several joined by + act as one ensemble (the mean of their actions)")
    ap.add_argument("--scenes", required=True, help="comma-separated held-out scene seeds")
    ap.add_argument("--task", default="open_drawer")
    ap.add_argument("--noises", default="0,0.01,0.03", help="start noises (m) to evaluate at")
    ap.add_argument("--episodes", type=int, default=50, help="evaluation goals per scene")
    ap.add_argument("--stop-at-goal", type=float, default=0.0, help="x eps (evaluate.stop_at_goal; 0: full episodes)")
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
    from val_lerobot.rl.latent_space import CVAELatents, VQLatents

    torch.set_num_threads(1)
    if (args.vqvae is None) == (args.cvae is None):
        raise SystemExit("give the latent space the policies act on: --vqvae PATH or --cvae PATH")
    space = (VQLatents(load_pretrained(args.vqvae, "val_vqvae")) if args.vqvae
             else CVAELatents(load_pretrained(args.cvae, "val_ccvae")))
    policies = {}
    for item in args.policy:
        name, _, path = item.partition("=")
        members = [load_pretrained(p, "val_awac").eval() for p in path.split("+")]
        policies[name] = members[0] if len(members) == 1 else MeanEnsemble(members)
    scenes = [int(s) for s in args.scenes.split(",")]
    noises = [float(n) for n in args.noises.split(",")]
    env = make_sim_env(48)
    rows, t0 = [], time.perf_counter()
    try:
        for scene in scenes:
            goals = make_goals(env, [scene], args.episodes, [args.task], seed=args.seed)
            for name, policy in policies.items():
                stop = args.stop_at_goal * policy.config.goal_epsilon if args.stop_at_goal > 0 else None
                row = {"policy": name, "scene": scene, "episodes": len(goals), "successes": {}}
                for noise in noises:
                    res = run_goals(env, lambda g: goal_agent(policy, space, g, stop), goals, args.episode_steps,
                                    desc=f"{name} {scene} noise {noise:g}", start_noise=noise)
                    row["successes"][f"{noise:g}"] = sum(r.success for r in res)
                rows.append(row)
                print(f"{name} {scene}: " + ", ".join(f"{k} m: {v}/{len(goals)}" for k, v in row["successes"].items()),
                      flush=True)
    finally:
        env.close()

    print("\n| policy | scene | " + " | ".join(f"start noise {n:g} m" for n in noises) + " |")
    print("|---|---|" + "---|" * len(noises))
    for r in rows:
        print(f"| {r['policy']} | {r['scene']} | " + " | ".join(str(v) for v in r["successes"].values()) + " |")
    for name in policies:
        mine = [r for r in rows if r["policy"] == name]
        n = sum(r["episodes"] for r in mine)
        print(f"| {name} | all {len(mine)} (of {n}) | "
              + " | ".join(str(sum(r["successes"][f"{x:g}"] for r in mine)) for x in noises) + " |")
    if args.json:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
        args.json.write_text(json.dumps({"commit": commit, "command": " ".join([sys.executable, *sys.argv]),
                                         "task": args.task, "seed": args.seed, "noises": noises,
                                         "stop_at_goal": args.stop_at_goal,
                                         "seconds": round(time.perf_counter() - t0, 1), "rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
