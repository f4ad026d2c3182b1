"""What an agent that stops at its goal would score, for several stop distances, from one rollout per goal.

    .venv/bin/python benchmarks/headline/stop_sweep.py runs/headline_expl/online/val-open_drawer-seed{0,1,2} \\
        --ks 0.6,0.8,1,1.2,1.5 --json benchmarks/headline/results/stop-sweep-2026-12-17.json

Per run directory (a headline run: its config.yaml, online/DONE.json and evaluate/goals_practised.npz)
and each of its policies (offline, online), every evaluation goal of its task is replayed with the
deterministic policy for the full episode, as the evaluate phase does. At every step it records the
latent distance to the goal (in units of the run's eps) and the task predicate. An agent with
`stop_at_goal=k` follows the same trajectory up to its first frame within k x eps (from its first
action on) and ends there, so its success is the predicate at that frame: one rollout scores every k.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def trajectories(run_dir: Path, phase: str, policy_path: str, env, max_goals: int) -> tuple[str, list[dict]]:
    """Per goal: latent distance / eps and predicate after each action of the full-length episode."""
    import torch
    import yaml

    from val_lerobot.constants import ENV_OBS_ENV_STATE, ENV_OBS_IMAGE
    from val_lerobot.eval.goals import load_goals
    from val_lerobot.recipes.phases.common import load_pretrained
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
        dist, ok = [], []
        for _ in range(steps):
            obs, *_ = env.step(agent.act(obs, info))
            with torch.no_grad():
                z = space.encode(images_to_tensor(obs[ENV_OBS_IMAGE])[None], x0).float()
            dist.append(float(torch.linalg.vector_norm(z - agent.goal)) / eps)
            ok.append(bool(TASKS[task].success(g.env_state, obs[ENV_OBS_ENV_STATE])))
        out.append({"distance_eps": dist, "success": ok})
    return task, out


def score(rows: list[dict], k: float | None) -> tuple[int, int]:
    """(successes, episodes the agent ended itself) with stop_at_goal=k; None: fixed length."""
    wins = stopped = 0
    for r in rows:
        hit = None if k is None else next((i for i, d in enumerate(r["distance_eps"][:-1]) if d <= k), None)
        wins += r["success"][-1 if hit is None else hit]
        stopped += hit is not None
    return wins, stopped


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--ks", default="0.6,0.8,1,1.2,1.5", help="stop distances, x eps")
    ap.add_argument("--goals", type=int, default=50, help="evaluation goals per run and policy")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()

    import gymnasium as gym
    import torch
    import yaml

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.constants import GYM_ENV_ID

    torch.set_num_threads(1)
    ks = [float(k) for k in args.ks.split(",")]
    env = gym.make(GYM_ENV_ID, image_size=48)
    print("| run | policy | fixed length | " + " | ".join(f"k = {k:g} (stopped)" for k in ks) + " |")
    print("|---|---|---|" + "---|" * len(ks))
    results = []
    for run_dir in args.runs:
        cfg = yaml.safe_load((run_dir / "config.yaml").read_text())
        policies = {"online": str(run_dir / "online" / "model")}
        if cfg["offline"].get("path"):
            policies = {"offline": cfg["offline"]["path"], **policies}
        for phase, path in policies.items():
            task, rows = trajectories(run_dir, phase, path, env, args.goals)
            fixed = score(rows, None)[0]
            by_k = {k: score(rows, k) for k in ks}
            results.append({"run": str(run_dir), "policy": phase, "task": task, "episodes": len(rows), "fixed": fixed,
                            "stop": {f"{k:g}": {"successes": w, "stopped": s} for k, (w, s) in by_k.items()}})
            print(f"| `{run_dir.name}` | {phase} | {fixed}/{len(rows)} | "
                  + " | ".join(f"{w} ({s})" for w, s in by_k.values()) + " |", flush=True)
    env.close()
    if args.json:
        args.json.write_text(json.dumps({"ks": ks, "results": results}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
