"""Does the learner's own practice signal track its true success? (no simulator predicate in the signal)

    .venv/bin/python lab/headline/self_signal.py 'runs/**/online/curve.jsonl' [--task open_drawer]

For every online run with a learning curve, each interval between two curve points gives the share
of that interval's practice episodes that came within eps of their own affordance goal (the learner's
reward, `goal_reached_on_the_way` in online/metrics.jsonl) and the true success of the curve point at
its start and at its end (the simulator's predicate). Printed: their correlation pooled over all
intervals, and within runs (each run's mean removed), which is what choosing a checkpoint of one run
by the learner's own signal would rely on.
"""

from __future__ import annotations

import argparse
import glob
import json
from pathlib import Path

import numpy as np


def jsonl(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def intervals(curve_path: Path, task: str) -> list[tuple[float, int, int]]:
    """(reached share, success at the start, success at the end) per curve interval with episodes."""
    metrics = curve_path.with_name("metrics.jsonl")
    if not metrics.is_file():
        return []
    curve = jsonl(curve_path)
    if not curve or task not in curve[0]["summary"]:
        return []
    episodes = jsonl(metrics)
    steps = [p["env_steps"] for p in curve]
    wins = [p["summary"][task]["successes"] for p in curve]
    out = []
    for k in range(len(curve) - 1):
        inside = [e for e in episodes if steps[k] < e["env_steps"] <= steps[k + 1]]
        if inside:
            share = float(np.mean([e.get("goal_reached_on_the_way", e["latent_goal_reached"]) for e in inside]))
            out.append((share, wins[k], wins[k + 1]))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pattern", help="a glob (recursive **) of online/curve.jsonl files")
    ap.add_argument("--task", default="open_drawer")
    args = ap.parse_args()
    runs = [np.array(r, dtype=float) for r in (intervals(Path(p), args.task)
                                              for p in sorted(glob.glob(args.pattern, recursive=True))) if r]
    if not runs:
        raise SystemExit(f"no online run with a {args.task} learning curve matches {args.pattern}")
    pooled = np.concatenate(runs)
    within = np.concatenate([r - r.mean(axis=0) for r in runs if len(r) > 1])
    print(f"{len(runs)} runs, {len(pooled)} intervals")
    for name, a in (("pooled", pooled), ("within runs", within)):
        start, end = (np.corrcoef(a[:, 0], a[:, j])[0, 1] for j in (1, 2))
        print(f"{name}: reached share vs success at the interval's start {start:.2f}, at its end {end:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
