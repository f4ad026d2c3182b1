"""Success rate of every scripted expert over training-seed scenes where its task is possible.

    .venv/bin/python benchmarks/bench_experts.py [--scenes 100] [--split train] [--start 0] [--noise 0.0]
        [--tasks a,b] [--play 0] [--out FILE.json]

For each task of `sim/tasks.py`, walks the scene seeds of --split (training by default; the
held-out split is where evaluation makes its goal images) from its first seed + --start upwards, keeps the
first --scenes seeds whose reset info lists the task as possible, rolls the task's expert out
there for EXPERT_EPISODE_STEPS steps (through the shared rollout loop, rendering off: the
experts read only ground truth) and judges success with the task's predicate on the final
environment state. Also reports the steps each script took before holding still, and whether
the last frames are still (end effector and environment state moved < 1 mm over the final
5 steps), which is what makes the last frame a clean goal image.

With --play N it also rolls out N play episodes (one per scene, from the same first seed) and
reports how often each task's condition holds at their end where it did not at their start:
the spread of outcomes of the prior data.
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
    ap.add_argument("--split", choices=["train", "heldout"], default="train", help="scene seeds to use")
    ap.add_argument("--start", type=int, default=0, help="offset of the first seed within the split's range")
    ap.add_argument("--play", type=int, default=0, help="also roll out this many play episodes")
    ap.add_argument("--noise", type=float, default=0.0, help="action noise std of the experts (action units)")
    ap.add_argument("--tasks", type=str, default="", help="comma-separated task names (default: all)")
    ap.add_argument("--out", type=Path, default=None, help="also write the figures as JSON here")
    args = ap.parse_args()

    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401  (registers the env)
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.sim.experts import EXPERT_EPISODE_STEPS, run_expert
    from val_lerobot.rollout import rollout
    from val_lerobot.sim.play import PlayPolicy
    from val_lerobot.sim.splits import HELDOUT_SEEDS, TRAIN_SEEDS
    from val_lerobot.sim.tasks import TASK_NAMES, TASKS, possible_tasks

    tasks = [t for t in args.tasks.split(",") if t] or TASK_NAMES
    unknown = sorted(set(tasks) - set(TASK_NAMES))
    if unknown:
        print(f"bench_experts: unknown task(s) {unknown}; expected some of {TASK_NAMES}", file=sys.stderr)
        return 2

    seeds = TRAIN_SEEDS if args.split == "train" else HELDOUT_SEEDS
    first = seeds.start + args.start
    env = gym.make(GYM_ENV_ID, scene_seed=first, render=False, max_episode_steps=EXPERT_EPISODE_STEPS)
    # Which tasks each scene affords is a function of its initial state: scan once.
    scenes: dict[str, list[int]] = {t: [] for t in tasks}
    seed = first
    while any(len(v) < args.scenes for v in scenes.values()):
        if seed not in seeds:
            raise SystemExit(f"ran out of {args.split} seeds")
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
    play_rows = []
    if args.play:
        t0 = time.perf_counter()
        counts = {t: [0, 0] for t in TASK_NAMES}  # achieved, possible at start
        changed = 0
        for k in range(args.play):
            policy = PlayPolicy(env, seed=k)
            ep = rollout(env, policy, policy.episode_length, first + k)
            s0, s1 = ep.env_states[0], ep.env_states[-1]
            changed += bool(np.abs(s1 - s0).max() > 0.01)
            for t in possible_tasks(s0):
                counts[t][1] += 1
                counts[t][0] += bool(TASKS[t].success(s1, s1))
        play_rows = dict(
            episodes=args.play,
            changed=changed / args.play,
            seconds=time.perf_counter() - t0,
            achieved={t: (a / n if n else None, n) for t, (a, n) in counts.items()},
        )
    env.close()

    print(f"scripted experts: {args.scenes} {args.split} scenes per task from seed {first}, noise {args.noise}")
    print(f"{'task':<16} {'scenes':>6} {'success':>8} {'steps mean':>10} {'steps max':>9} {'still':>6} {'s':>6}")
    for r in rows:
        print(
            f"{r['task']:<16} {r['scenes']:>6} {r['success']:>8.1%} {r['steps_mean']:>10.1f} {r['steps_max']:>9d} "
            f"{r['still_at_end']:>6.0%} {r['seconds']:>6.1f}"
        )
    for r in rows:
        if r["failed_seeds"]:
            print(f"  {r['task']} failed in scenes {r['failed_seeds'][:30]}")
    if play_rows:
        print(f"play: {args.play} episodes (scenes {first}..{first + args.play - 1}), "
              f"{play_rows['changed']:.0%} changed the scene, {play_rows['seconds']:.1f} s")
        print(f"{'task':<16} {'possible':>8} {'achieved at end':>16}")
        for t, (rate, n) in play_rows["achieved"].items():
            print(f"{t:<16} {n:>8} {('-' if rate is None else f'{rate:.0%}'):>16}")
    if args.out is not None:
        out = dict(args=vars(args) | {"out": str(args.out)}, rows=rows, play=play_rows)
        args.out.write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
