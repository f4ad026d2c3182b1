"""The representation and affordance metrics at scale: VQ-VAE + PixelCNN and the CCRIG CVAE trained on >= 1,000 play
trajectories, then affordance precision/coverage, reconstruction MSE and NLL on held-out scenes.

    .venv/bin/python benchmarks/bench_affordance.py --run-dir runs/bench_affordance \
        [--episodes 1000] [--vqvae-steps 6000] [--pixelcnn-steps 3000] [--ccvae-steps 6000] \
        [--heldout-scenes 16] [--threads 0] [--out outputs/bench_affordance.json]

Three product commands, each resumable (rerun the same line after a kill and it goes on):
  1. val-train: collect the prior data, train the VQ-VAE and the PixelCNN (offline/online/eval skipped),
  2. val-train: the CVAE of CCRIG on the same dataset,
  3. val-eval affordance: every metric on held-out scenes with held-out objects, and the PNG grids,
     at the reward's eps (4.0) and at eps calibrated to the trained latent scale.
Writes one JSON with the commit, each command line, its wall time and the reports.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent


def _run(cmd: list[str], log: Path) -> float:
    """Run a product command with its output in `log`; returns wall seconds, raises on failure."""
    print("$", shlex.join(cmd), flush=True)
    t = time.perf_counter()
    with open(log, "ab") as f:
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=ROOT)
    if rc != 0:
        raise SystemExit(f"command failed with exit {rc}; see {log}")
    return time.perf_counter() - t


def _commit() -> str:
    return subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run-dir", type=Path, default=Path("runs/bench_affordance"))
    ap.add_argument("--episodes", type=int, default=1000, help="play trajectories of prior data")
    ap.add_argument("--vqvae-steps", type=int, default=6000, help="VQ-VAE updates of batch 128")
    ap.add_argument("--pixelcnn-steps", type=int, default=3000, help="PixelCNN updates of batch 32")
    ap.add_argument("--ccvae-steps", type=int, default=6000, help="CVAE updates of batch 128")
    ap.add_argument("--heldout-scenes", type=int, default=16)
    ap.add_argument("--k", type=int, default=32, help="goals sampled per scene")
    ap.add_argument("--eps-relative", type=float, default=0.5,
                    help="second evaluation: eps = this x the median outcome distance across scenes")
    ap.add_argument("--threads", type=int, default=0, help="torch threads for training (0: one per core)")
    ap.add_argument("--out", type=Path, default=Path("outputs/bench_affordance.json"))
    args = ap.parse_args()

    r = args.run_dir.resolve()
    r.mkdir(parents=True, exist_ok=True)
    log = r / "bench.log"
    common = ["recipe=offline_then_online", "skip=offline,online,evaluate", f"threads={args.threads}",
              "checkpoint_every=500"]
    val_cmd = [str(BIN / "val-train"), *common, f"run_dir={r / 'val'}", f"data.num_episodes={args.episodes}",
               f"represent.steps={args.vqvae_steps}", f"afford.steps={args.pixelcnn_steps}"]
    ccrig_cmd = [str(BIN / "val-train"), *common, f"run_dir={r / 'ccrig'}", f"data.root={r / 'val' / 'prior'}",
                 "represent.model=ccvae", "afford.model=ccvae", f"represent.steps={args.ccvae_steps}"]
    models = [f"vqvae={r / 'val/represent/model'}", f"pixelcnn={r / 'val/afford/model'}",
              f"ccvae={r / 'ccrig/represent/model'}", f"heldout_scenes={args.heldout_scenes}", f"k={args.k}"]
    eval_abs = [str(BIN / "val-eval"), "affordance", *models, f"out_dir={r / 'eval_eps4'}", "eps=4.0"]
    eval_rel = [str(BIN / "val-eval"), "affordance", *models, f"out_dir={r / 'eval_rel'}",
                f"eps_relative={args.eps_relative}"]

    result: dict = {"commit": _commit(), "command": shlex.join(sys.argv), "load_before": os.getloadavg()[0],
                    "steps": []}
    for name, cmd in [("val (collect + vqvae + pixelcnn)", val_cmd), ("ccrig (cvae)", ccrig_cmd),
                      ("eval eps=4.0", eval_abs), (f"eval eps={args.eps_relative} x scale", eval_rel)]:
        seconds = _run(cmd, log)
        result["steps"].append({"name": name, "command": shlex.join(cmd), "wall_s": seconds,
                                "load_after": os.getloadavg()[0]})
        print(f"  {name}: {seconds:.0f} s", flush=True)
    for phase in ("collect", "represent", "afford"):
        done = r / "val" / phase / "DONE.json"
        if done.exists():
            result[f"val_{phase}"] = json.loads(done.read_text())
    cdone = r / "ccrig" / "represent" / "DONE.json"
    if cdone.exists():
        result["ccrig_represent"] = json.loads(cdone.read_text())
    for key in ("eval_eps4", "eval_rel"):
        result[key] = json.loads((r / key / "report.json").read_text())
        for model, m in result[key]["affordance"]["models"].items():
            print(f"{key}: {model:22s} precision {m['precision']:.3f} coverage {m['coverage']:.3f}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2, default=str) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
