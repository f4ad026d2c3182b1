"""What the headline's policies do on their evaluation goals, in their own latent and in the sim.

    .venv/bin/python lab/headline/diagnose.py runs/headline [--goals 10] [--out outputs/headline_diagnosis.json]

For every online run directory of a headline run (runs/headline/online/<method>-<task>-seed<s>) and
each of its two policies (after offline, after online), it replays the first `--goals` evaluation
goals of the run's task with the deterministic policy, as the evaluate phase does, and reports per
(method, task, policy), averaged over seeds and goals:
  - d0 / eps and dT / eps: the latent distance to the goal at the first and at the last frame, in
    units of the run's reward eps (what the learner is rewarded for getting below 1);
  - success: the task predicate (what the benchmark counts);
  - moved: the fraction of episodes where the task's object moved at all (a drawer opened or an
    object shifted by more than 1 cm, the button pressed), i.e. the policy touched what it had to.
A policy that brings dT / eps down without "moved" reaches the goal image's arm pose and leaves
the scene as it was.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

def _object_moved(s0: dict, s: dict) -> bool:
    d = np.array([s[f"object_{k}"] - s0[f"object_{k}"] for k in "xyz"])
    return bool(np.hypot(d[0], d[1]) > 0.01 or d[2] > 0.01)


MOVED = {
    "open_drawer": lambda s0, s: s["handle_drawer_opening"] - s0["handle_drawer_opening"] > 0.01,
    "press_button": lambda s0, s: s["button_pressed"] > 0.5 or s["button_depth"] > 0.004,
    "lift_object": _object_moved,
}
"""Did the episode change what the task is about (from the env state at the start and the end)?"""


def diagnose_run(run_dir: Path, goals_per_run: int, env) -> dict[str, dict]:
    import torch

    from val_lerobot.constants import ENV_OBS_ENV_STATE, ENV_OBS_IMAGE
    from val_lerobot.eval.goals import load_goals
    from val_lerobot.policies import load_pretrained
    from val_lerobot.rl.agent import GoalReachingAgent, images_to_tensor
    from val_lerobot.rl.latent_space import CVAELatents, VQLatents
    from val_lerobot.sim.state import IDX
    from val_lerobot.sim.tasks import TASKS

    import yaml

    cfg = yaml.safe_load((run_dir / "config.yaml").read_text())
    task = cfg["evaluate"]["tasks"][0]
    eps = json.loads((run_dir / "online" / "DONE.json").read_text())["epsilon"]
    rep = cfg["represent"]
    space = (CVAELatents(load_pretrained(rep["path"], "val_ccvae")) if rep["model"] == "ccvae"
             else VQLatents(load_pretrained(rep["path"], "val_vqvae")))
    policies = {"online": run_dir / "online" / "model"}
    offline = cfg["offline"].get("path")
    if offline:
        policies = {"offline": Path(offline), **policies}
    goals = [g for g in load_goals(run_dir / "evaluate" / "goals_practised.npz") if g.task == task][:goals_per_run]
    steps = cfg["evaluate"]["episode_steps"]
    named = lambda s: {k: float(s[i]) for k, i in IDX.items()}  # noqa: E731
    out = {}
    for name, path in policies.items():
        policy = load_pretrained(str(path), "val_awac")
        policy.eval()
        rows = []
        for g in goals:
            agent = GoalReachingAgent(policy, space, goal_image=g.image, deterministic=True)
            obs, info = env.reset(options={"scene_seed": g.scene_seed})
            agent.reset(obs, info)
            x0, s0 = images_to_tensor(obs[ENV_OBS_IMAGE])[None], named(obs[ENV_OBS_ENV_STATE])
            with torch.no_grad():
                d0 = float(torch.linalg.vector_norm(space.encode(x0, x0).float() - agent.goal))
            for _ in range(steps):
                obs, *_ = env.step(agent.act(obs, info))
            with torch.no_grad():
                zT = space.encode(images_to_tensor(obs[ENV_OBS_IMAGE])[None], x0).float()
            sT = obs[ENV_OBS_ENV_STATE]
            rows.append({"d0": d0 / eps, "dT": float(torch.linalg.vector_norm(zT - agent.goal)) / eps,
                         "success": bool(TASKS[task].success(g.env_state, sT)), "moved": bool(MOVED[task](s0, named(sT)))})
        out[name] = {k: float(np.mean([r[k] for r in rows])) for k in rows[0]}
    return {"task": task, "method": run_dir.name.split("-")[0], "eps": eps, "policies": out}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("headline_dir", type=Path)
    ap.add_argument("--goals", type=int, default=10, help="evaluation goals replayed per run and policy")
    ap.add_argument("--out", type=Path, default=Path("outputs/headline_diagnosis.json"))
    args = ap.parse_args()

    import gymnasium as gym
    import torch
    from tqdm.auto import tqdm

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.constants import GYM_ENV_ID

    torch.set_num_threads(1)
    env = gym.make(GYM_ENV_ID, image_size=48)
    runs = sorted(p for p in (args.headline_dir / "online").iterdir() if (p / "evaluate" / "DONE.json").is_file())
    results = [diagnose_run(r, args.goals, env) for r in tqdm(runs, desc="runs")]
    env.close()
    table: dict = {}
    for r in results:
        for policy, m in r["policies"].items():
            table.setdefault((r["method"], r["task"], policy), []).append(m)
    print(f"{'method':8} {'task':13} {'policy':8} {'d0/eps':>7} {'dT/eps':>7} {'moved':>6} {'success':>7}  (runs)")
    summary = []
    for (method, task, policy), ms in sorted(table.items()):
        mean = {k: float(np.mean([m[k] for m in ms])) for k in ms[0]}
        summary.append({"method": method, "task": task, "policy": policy, "runs": len(ms), **mean})
        print(f"{method:8} {task:13} {policy:8} {mean['d0']:7.2f} {mean['dT']:7.2f} {mean['moved']:6.0%} "
              f"{mean['success']:7.0%}  ({len(ms)})")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"goals_per_run": args.goals, "summary": summary, "runs": results}, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
