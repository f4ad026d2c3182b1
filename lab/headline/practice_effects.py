"""Does a task happen in practice, and how much of each update is practice?

    .venv/bin/python lab/headline/practice_effects.py runs/hl4/online/val-*-seed0 \\
        --prior runs/hl4/models/val/prior [--tasks open_drawer,press_button,lift_object] [--json F]

For each run directory with an online phase, every practice episode of its experience dataset is read
(environment states only, no images) and, per task that the episode's first frame affords, it is
counted whether the task's effect (the drawer open, the button pressed, the object lifted: the
simulator's own predicates, `sim/tasks.py`) holds at some frame and at the last frame. The prior play
data is counted the same way, for scale. Practice batches are drawn uniformly from a replay buffer that
holds the prior data too (VAL's), so the share of practice transitions in an update's batch is
practice frames / (prior frames + practice frames) at the end of the run, the most it ever is, plus
`online.practice_share` where a run set one (1 from scratch, 0 in the prior-only control).
"""

from __future__ import annotations

import argparse
import glob
import json
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from val_lerobot import constants as K
from val_lerobot.sim.tasks import TASKS

DEFAULT_TASKS = ("open_drawer", "press_button", "lift_object")


def episode_states(root: Path) -> list[np.ndarray]:
    """Environment states of every episode of a LeRobot dataset root, in frame order."""
    files = sorted(glob.glob(str(root / "data" / "*" / "*.parquet")))
    df = pd.concat([pd.read_parquet(f, columns=["episode_index", "frame_index", K.OBS_ENV_STATE]) for f in files])
    df = df.sort_values(["episode_index", "frame_index"])
    return [np.stack(g[K.OBS_ENV_STATE].to_numpy()) for _, g in df.groupby("episode_index", sort=True)]


def count_effects(episodes: list[np.ndarray], tasks: tuple[str, ...]) -> dict:
    """Per task: episodes that afford it at their first frame, and of those, how many show its effect at
    some frame and at the last frame."""
    out = {}
    for name in tasks:
        task = TASKS[name]
        afforded = [s for s in episodes if task.is_possible(s[0])]
        ever = sum(any(task.effect(x) for x in s) for s in afforded)
        last = sum(bool(task.effect(s[-1])) for s in afforded)
        out[name] = {"afforded": len(afforded), "ever": ever, "at_last": last}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--prior", type=Path, required=True, help="the prior dataset root the runs' buffers held")
    ap.add_argument("--tasks", default=",".join(DEFAULT_TASKS))
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    tasks = tuple(args.tasks.split(","))

    prior = episode_states(args.prior)
    prior_frames = sum(len(s) for s in prior)
    result = {"prior": {"episodes": len(prior), "frames": prior_frames, "effects": count_effects(prior, tasks)}, "runs": []}
    for run in args.runs:
        episodes = episode_states(run / "online" / "experience")
        frames = sum(len(s) for s in episodes)
        done = json.loads((run / "online" / "DONE.json").read_text())
        online = yaml.safe_load((run / "config.yaml").read_text())["online"]
        if not online.get("learn_from_practice", True):
            share = 0.0  # the prior-only control stores no practice episode
        elif not online.get("prior_in_buffer", True):
            share = 1.0  # from scratch: practice is all the buffer holds
        else:  # uniform rows draw practice in proportion; practice_share rows draw nothing else
            p = online.get("practice_share", 0.0)
            share = p + (1 - p) * frames / (prior_frames + frames)
        result["runs"].append({
            "run": str(run),
            "episodes": len(episodes),
            "frames": frames,
            "updates": done.get("updates"),
            "practice_share_of_batch": share,
            "effects": count_effects(episodes, tasks),
        })

    def cells(effects: dict) -> str:
        return " | ".join(f"{e['ever']}/{e['afforded']} ({e['at_last']})" for e in effects.values())

    print(f"| data | episodes | share of a practice batch | {' | '.join(tasks)} |")
    print("|---|---|---|" + "---|" * len(tasks))
    p = result["prior"]
    print(f"| prior play ({p['frames']:,} frames) | {p['episodes']} | - | {cells(p['effects'])} |")
    for r in result["runs"]:
        print(f"| {Path(r['run']).name} | {r['episodes']} | {r['practice_share_of_batch']:.2%} | {cells(r['effects'])} |")
    print("cells: episodes whose effect holds at some frame / episodes whose first frame affords the task (at the last frame)")
    if args.json:
        args.json.write_text(json.dumps(result, indent=1))
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
