"""Score a finished headline table's policies again under another evaluation setting: the agent's own stop.

    .venv/bin/python benchmarks/headline/reevaluate.py benchmarks/headline/results/headline-2026-12-17.json \\
        --headline-dir runs/headline --stop-at-goal 1.0 --jobs 2 \\
        --json benchmarks/headline/results/headline-2026-12-17-stop1.json --doc runs/headline/stop.md

Every run of the table (its JSON's `runs`, their folders under --headline-dir/online) has an offline
and an online policy (scratch: online only). Each is evaluated again with `val-eval` on the same
expert goals as the run's evaluate phase (same scene, task, seed, goal frame and episode count), with
`stop_at_goal` set: the agent ends an episode at the first frame within that many times the run's
reward eps of the goal image's latent, and the simulator's predicate judges the state there. With
`--stop-at-goal 0` it must reproduce the run's own numbers (a check of the goals).

Writes a copy of the table's JSON with each run's offline/online summaries replaced (learning curves
dropped: they were measured with fixed-length episodes) and renders it with report.py into --doc.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
VAL_EVAL = Path(sys.executable).with_name("val-eval")


def eval_command(run_dir: Path, policy: str, stop: float, epsilon: float, out: Path) -> list[str]:
    """The val-eval command that scores `policy` on `run_dir`'s own practised-scene goals."""
    cfg = yaml.safe_load((run_dir / "config.yaml").read_text())
    ev, rep = cfg["evaluate"], cfg["represent"]
    encoder = f"ccvae={rep['path']}" if rep["model"] == "ccvae" else f"vqvae={rep['path']}"
    return [str(VAL_EVAL), f"policy={policy}", encoder, f"scene_seeds=[{cfg['online']['scene_seeds'][0]}]",
            f"tasks=[{','.join(ev['tasks'])}]", f"episodes_per_task={ev['episodes_per_task']}",
            f"episode_steps={ev['episode_steps']}", f"goal_frame={ev['goal_frame']}", f"seed={cfg['seed']}",
            f"stop_at_goal={stop}", f"goal_epsilon={epsilon}", f"out={out}"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table", type=Path, help="the headline JSON written by run.py")
    ap.add_argument("--headline-dir", type=Path, required=True, help="its out_dir= (holds online/<method>-<task>-seed<s>)")
    ap.add_argument("--stop-at-goal", type=float, required=True, help="x eps (0: fixed-length episodes, as the table)")
    ap.add_argument("--jobs", type=int, default=2, help="val-eval processes at a time")
    ap.add_argument("--out-dir", type=Path, default=None, help="per-policy results; default <headline-dir>/reeval-stop<S>")
    ap.add_argument("--json", type=Path, required=True)
    ap.add_argument("--doc", type=Path, required=True, help="Markdown file report.py writes the table into")
    args = ap.parse_args()
    if args.stop_at_goal < 0:
        raise SystemExit(f"--stop-at-goal {args.stop_at_goal}: expected >= 0")

    t0 = time.perf_counter()
    table = json.loads(args.table.read_text())
    out_dir = args.out_dir or args.headline_dir / f"reeval-stop{args.stop_at_goal:g}"
    out_dir.mkdir(parents=True, exist_ok=True)
    jobs = []  # (row, command, result path)
    for row in table["runs"]:
        run_dir = args.headline_dir / "online" / f"{row['method']}-{row['task']}-seed{row['seed']}"
        cfg = yaml.safe_load((run_dir / "config.yaml").read_text())
        policies = {"online": str(run_dir / "online" / "model")}
        if row.get("offline") and cfg["offline"].get("path"):
            policies = {"offline": cfg["offline"]["path"], **policies}
        for phase, policy in policies.items():
            res = out_dir / f"{run_dir.name}-{phase}.json"
            jobs.append((row, eval_command(run_dir, policy, args.stop_at_goal, row["epsilon"], res), res))

    def one(job) -> None:
        row, cmd, res = job
        if not res.is_file():  # resumable: a finished evaluation is kept
            with open(res.with_suffix(".log"), "w") as log:
                subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, check=True, cwd=ROOT,
                               env={**os.environ, "OMP_NUM_THREADS": "1"})
        s = json.loads(res.read_text())["summary"][row["task"]]
        print(f"{res.name}: {s['successes']} of {s['episodes']}", flush=True)

    with ThreadPoolExecutor(args.jobs) as pool:
        list(pool.map(one, jobs))

    new = {**table, "runs": [], "reevaluated": {
        "from": str(args.table), "stop_at_goal": args.stop_at_goal, "seconds": time.perf_counter() - t0,
        "command": shlex.join([sys.executable, *sys.argv]),
        "commit": subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip(),
        "fixed_length": {}}}
    for row in table["runs"]:
        new_row = {**row, "curve": []}
        for phase in ("offline", "online"):
            name = f"{row['method']}-{row['task']}-seed{row['seed']}-{phase}"
            res = out_dir / f"{name}.json"
            if res.is_file():
                new["reevaluated"]["fixed_length"][name] = row.get(phase)
                new_row[phase] = json.loads(res.read_text())["summary"][row["task"]]
        new["runs"].append(new_row)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(new, indent=2) + "\n")
    print(f"wrote {args.json}")
    return subprocess.call([sys.executable, str(Path(__file__).with_name("report.py")), str(args.json), "--doc",
                            str(args.doc)], cwd=ROOT)


if __name__ == "__main__":
    raise SystemExit(main())
