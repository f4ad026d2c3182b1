"""Online practice throughput with and without rollout worker processes (`online.workers`).

    .venv/bin/python benchmarks/bench_online.py --models runs/headline/models \
        [--workers 1,2] [--updates 1.0,0.25] [--steps 260,780] [--threads 1] [--out outputs/bench_online.json]

Each configuration is the product command, `val-train` with the online phase only (a fresh AWAC
at the paper's sizes, batch 1024, on the given prior data and trained VQ-VAE + PixelCNN), run at
two env-step budgets; the throughput is the difference of steps over the difference of the online
phase's wall times, so the phase's fixed costs (loading the prior latents, sampling the goal pool,
starting the workers) cancel out. `--models` is a headline models folder (or a bench_affordance
run) as `benchmarks/headline/run.py` reads it.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
sys.path.insert(0, str(ROOT / "benchmarks" / "headline"))

from run import model_paths  # noqa: E402  (benchmarks/headline/run.py)


def online_seconds(cmd: list[str], run_dir: Path) -> float:
    r = subprocess.run([*cmd, f"run_dir={run_dir}"], capture_output=True, text=True, cwd=ROOT)
    if r.returncode != 0:
        raise SystemExit(f"exit {r.returncode}: {shlex.join(cmd)}\n{r.stderr[-2000:]}")
    return float(json.loads((run_dir / "online" / "DONE.json").read_text())["seconds"])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", type=Path, required=True, help="a headline models folder (prior data and models)")
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--updates", default="1.0,0.25", help="online.updates_per_env_step values")
    ap.add_argument("--steps", default="260,780", help="the two env-step budgets (multiples of 2 x 65)")
    ap.add_argument("--threads", type=int, default=1, help="torch threads of the learner")
    ap.add_argument("--out", type=Path, default=Path("outputs/bench_online.json"))
    args = ap.parse_args()

    prior, vqvae, pixelcnn, _ = model_paths(args.models.resolve())
    short, long = (int(s) for s in args.steps.split(","))
    base = [str(BIN / "val-train"), "recipe=offline_then_online", "skip=offline,evaluate", f"threads={args.threads}",
            f"data.root={prior}", f"represent.path={vqvae}", f"afford.path={pixelcnn}", "offline.batch_size=1024",
            "online.eval_every=0", "online.goal_pool=32", "checkpoint_every=100000"]
    result = {"command": shlex.join([sys.executable, *sys.argv]), "load_before": os.getloadavg()[0], "rows": []}
    print(f"{'workers':>7} {'updates/step':>12} {'env steps/s':>11} {'updates/s':>9}")
    with tempfile.TemporaryDirectory(prefix="bench_online_") as tmp:
        for upe in (float(u) for u in args.updates.split(",")):
            for workers in (int(w) for w in args.workers.split(",")):
                cfg = [*base, f"online.workers={workers}", f"online.updates_per_env_step={upe}"]
                t = {n: online_seconds([*cfg, f"online.env_steps={n}"], Path(tmp) / f"w{workers}-u{upe}-n{n}")
                     for n in (short, long)}
                rate = (long - short) / (t[long] - t[short])
                row = {"workers": workers, "updates_per_env_step": upe, "seconds": t, "env_steps_per_s": rate,
                       "updates_per_s": rate * upe, "load_after": os.getloadavg()[0]}
                result["rows"].append(row)
                print(f"{workers:>7} {upe:>12} {rate:>11.1f} {rate * upe:>9.1f}", flush=True)
    for upe in {r["updates_per_env_step"] for r in result["rows"]}:
        rows = {r["workers"]: r["env_steps_per_s"] for r in result["rows"] if r["updates_per_env_step"] == upe}
        if 1 in rows and len(rows) > 1:
            for w, v in rows.items():
                if w != 1:
                    print(f"updates/step {upe}: {w} workers = {v / rows[1]:.2f}x one")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
