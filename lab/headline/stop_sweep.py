"""What an agent that stops at its goal would score, for several stop distances, from one rollout per goal.

    .venv/bin/python lab/headline/stop_sweep.py runs/headline_expl/online/val-open_drawer-seed{0,1,2} \\
        --ks 0.6,0.8,1,1.2,1.5 --json lab/headline/results/stop-sweep-2026-12-17.json

Per run directory (a headline run: its config.yaml, online/DONE.json and evaluate/goals_practised.npz)
and each of its policies (offline, online), every evaluation goal of its task is replayed with the
deterministic policy for the full episode, as the evaluate phase does. At every step it records the
latent distance to the goal (in units of the run's eps) and the task predicate. An agent with
`stop_at_goal=k` follows the same trajectory up to its first frame within k x eps (from its first
action on) and ends there, so its success is the predicate at that frame: one rollout scores every k.
`--fractions F` also scores a stop distance of min(k, F x the first frame's distance to the goal), for
scenes whose goal images lie near 1 eps of their first frame (the agent could stop before moving).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def trajectories(run_dir: Path, phase: str, policy_path: str, env, max_goals: int) -> tuple[str, list[dict]]:
    """Per goal: latent distance / eps and predicate after each action of the full-length episode."""
    import torch
    import yaml

    from val_lerobot.constants import ENV_OBS_ENV_STATE, ENV_OBS_IMAGE
    from val_lerobot.eval.goals import load_goals
    from val_lerobot.policies import load_pretrained
    from val_lerobot.rl.agent import GoalReachingAgent, images_to_tensor
    from val_lerobot.rl.latent_space import CVAELatents, VQLatents
    from val_lerobot.sim.tasks import TASKS

    cfg = yaml.safe_load((run_dir / "config.yaml").read_text())
    task, steps = cfg["evaluate"]["tasks"][0], cfg["evaluate"]["episode_steps"]
    eps = json.loads((run_dir / "online" / "DONE.json").read_text())["epsilon"]
    rep = cfg["represent"]
    space = (CVAELatents(load_pretrained(rep["path"], "val_ccvae")) if rep["model"] == "ccvae"
             else VQLatents(load_pretrained(rep["path"], "val_vqvae")))
    policy = load_pretrained(policy_path, "val_awac")
    policy.eval()
    goals = [g for g in load_goals(run_dir / "evaluate" / "goals_practised.npz") if g.task == task][:max_goals]
    out = []
    for g in goals:
        agent = GoalReachingAgent(policy, space, goal_image=g.image, deterministic=True)
        obs, info = env.reset(options={"scene_seed": g.scene_seed})
        agent.reset(obs, info)
        x0 = images_to_tensor(obs[ENV_OBS_IMAGE])[None]
        with torch.no_grad():
            start = float(torch.linalg.vector_norm(space.encode(x0, x0).float() - agent.goal)) / eps
        dist, ok = [], []
        for _ in range(steps):
            obs, *_ = env.step(agent.act(obs, info))
            with torch.no_grad():
                z = space.encode(images_to_tensor(obs[ENV_OBS_IMAGE])[None], x0).float()
            dist.append(float(torch.linalg.vector_norm(z - agent.goal)) / eps)
            ok.append(bool(TASKS[task].success(g.env_state, obs[ENV_OBS_ENV_STATE])))
        out.append({"start_eps": start, "distance_eps": dist, "success": ok})
    return task, out


def score(rows: list[dict], k: float | None, fraction: float | None = None) -> tuple[int, int]:
    """(successes, episodes the agent ended itself) with stop_at_goal=k; None: fixed length. With `fraction`,
    the stop distance is min(k, fraction x the first frame's distance to the goal): the agent must have
    covered part of the way in the latent before it may call the goal reached."""
    wins = stopped = 0
    for r in rows:
        limit = k if k is None or fraction is None else min(k, fraction * r["start_eps"])
        hit = None if k is None else next((i for i, d in enumerate(r["distance_eps"][:-1]) if d <= limit), None)
        wins += r["success"][-1 if hit is None else hit]
        stopped += hit is not None
    return wins, stopped


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--ks", default="0.6,0.8,1,1.2,1.5", help="stop distances, x eps")
    ap.add_argument("--goals", type=int, default=50, help="evaluation goals per run and policy")
    ap.add_argument("--fractions", default="", help="also score each k with the stop distance min(k, this x the "
                    "first frame's distance to the goal), comma-separated")
    ap.add_argument("--policies", default="offline,online", help="which of each run's policies to replay")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()

    import gymnasium as gym
    import torch
    import yaml

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.constants import GYM_ENV_ID

    torch.set_num_threads(1)
    ks = [float(k) for k in args.ks.split(",")]
    fractions = [float(f) for f in args.fractions.split(",") if f]
    rules = [(k, None) for k in ks] + [(k, f) for f in fractions for k in ks]
    names = [f"k = {k:g}" + (f", <= {f:g} x start" if f is not None else "") for k, f in rules]
    env = gym.make(GYM_ENV_ID, image_size=48)
    print("| run | policy | start / eps | fixed length | " + " | ".join(f"{n} (stopped)" for n in names) + " |")
    print("|---|---|---|---|" + "---|" * len(rules))
    results = []
    for run_dir in args.runs:
        cfg = yaml.safe_load((run_dir / "config.yaml").read_text())
        policies = {"online": str(run_dir / "online" / "model")}
        if cfg["offline"].get("path"):
            policies = {"offline": cfg["offline"]["path"], **policies}
        for phase, path in policies.items():
            if phase not in args.policies.split(","):
                continue
            task, rows = trajectories(run_dir, phase, path, env, args.goals)
            fixed = score(rows, None)[0]
            by_rule = {n: score(rows, k, f) for n, (k, f) in zip(names, rules)}
            start = sorted(r["start_eps"] for r in rows)[len(rows) // 2]
            results.append({"run": str(run_dir), "policy": phase, "task": task, "episodes": len(rows), "fixed": fixed,
                            "start_eps_median": start,
                            "stop": {n: {"successes": w, "stopped": s} for n, (w, s) in by_rule.items()}})
            print(f"| `{run_dir.name}` | {phase} | {start:.2f} | {fixed}/{len(rows)} | "
                  + " | ".join(f"{w} ({s})" for w, s in by_rule.values()) + " |", flush=True)
    env.close()
    if args.json:
        import subprocess

        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
        args.json.write_text(json.dumps({"commit": commit, "command": " ".join([sys.executable, *sys.argv]),
                                         "ks": ks, "fractions": fractions,
                                         "results": results}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
