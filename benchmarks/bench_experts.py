"""Success rate of every scripted expert over training-seed scenes where its task is possible.

    .venv/bin/python benchmarks/bench_experts.py [--scenes 100] [--start 0] [--noise 0.0] [--tasks a,b] [--out FILE.json]

For each task of `sim/tasks.py`, walks the training scene seeds from --start upwards, keeps the
first --scenes seeds whose reset info lists the task as possible, rolls the task's expert out
there for EXPERT_EPISODE_STEPS steps (through the shared rollout loop, rendering off: the
experts read only ground truth) and judges success with the task's predicate on the final
environment state. Also reports the steps each script took before holding still, and whether
the last frames are still (end effector and environment state moved < 1 mm over the final
5 steps), which is what makes the last frame a clean goal image.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", type=int, default=100, help="scenes per task (where the task is possible)")
    ap.add_argument("--start", type=int, default=0, help="first training scene seed to consider")
    ap.add_argument("--noise", type=float, default=0.0, help="action noise std of the experts (action units)")
    ap.add_argument("--tasks", type=str, default="", help="comma-separated task names (default: all)")
    ap.add_argument("--out", type=Path, default=None, help="also write the figures as JSON here")
    args = ap.parse_args()

    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401  (registers the env)
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.sim.experts import EXPERT_EPISODE_STEPS, run_expert
    from val_lerobot.sim.splits import TRAIN_SEEDS
    from val_lerobot.sim.tasks import TASK_NAMES, possible_tasks

    tasks = [t for t in args.tasks.split(",") if t] or TASK_NAMES
    unknown = sorted(set(tasks) - set(TASK_NAMES))
    if unknown:
        print(f"bench_experts: unknown task(s) {unknown}; expected some of {TASK_NAMES}", file=sys.stderr)
        return 2

    env = gym.make(GYM_ENV_ID, scene_seed=args.start, render=False, max_episode_steps=EXPERT_EPISODE_STEPS)
    # Which tasks each scene affords is a function of its initial state: scan once.
    scenes: dict[str, list[int]] = {t: [] for t in tasks}
    seed = args.start
    while any(len(v) < args.scenes for v in scenes.values()):
        if seed not in TRAIN_SEEDS:
            raise SystemExit("ran out of training seeds")
        obs, info = env.reset(options={"scene_seed": seed})
        for t in possible_tasks(obs["env_state"]):
            if t in scenes and len(scenes[t]) < args.scenes:
                scenes[t].append(seed)
        seed += 1

    rows = []
    for t in tasks:
        t0 = time.perf_counter()
        ok, steps, still, failed = 0, [], 0, []
        for s in scenes[t]:
            run = run_expert(env, t, s, seed=s, noise=args.noise)
            ok += run.success
            if not run.success:
                failed.append(s)
            steps.append(run.steps_to_finish if run.steps_to_finish is not None else EXPERT_EPISODE_STEPS)
            ee = run.episode.states[-6:, :3]
            es = run.episode.env_states[-6:]
            still += bool(np.abs(np.diff(ee, axis=0)).max() < 1e-3 and np.abs(np.diff(es, axis=0)).max() < 1e-3)
        n = len(scenes[t])
        rows.append(
            dict(
                task=t,
                scenes=n,
                success=ok / n,
                steps_mean=float(np.mean(steps)),
                steps_max=int(np.max(steps)),
                still_at_end=still / n,
                seconds=time.perf_counter() - t0,
                failed_seeds=failed,
            )
        )
    env.close()

    print(f"scripted experts: {args.scenes} training scenes per task from seed {args.start}, noise {args.noise}")
    print(f"{'task':<16} {'scenes':>6} {'success':>8} {'steps mean':>10} {'steps max':>9} {'still':>6} {'s':>6}")
    for r in rows:
        print(
            f"{r['task']:<16} {r['scenes']:>6} {r['success']:>8.1%} {r['steps_mean']:>10.1f} {r['steps_max']:>9d} "
            f"{r['still_at_end']:>6.0%} {r['seconds']:>6.1f}"
        )
    for r in rows:
        if r["failed_seeds"]:
            print(f"  {r['task']} failed in scenes {r['failed_seeds'][:30]}")
    if args.out is not None:
        args.out.write_text(json.dumps(dict(args=vars(args) | {"out": str(args.out)}, rows=rows), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
