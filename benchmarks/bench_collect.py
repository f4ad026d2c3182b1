"""val-collect throughput: frames/s with 1 and 2 worker processes (target: 2 workers >= 1.8x one).

Each configuration collects the same play episodes (same seeds) into a fresh temporary dataset
through the product function `collect()` (what the val-collect command runs). Reported:

- steady frames/s: frames / time from "workers ready" to the last commit (the rate a long
  collection runs at);
- end-to-end frames/s: including process start-up and imports (what a short run feels like);
- CPU cost per frame of a worker (w) and of the writing parent (p), which do not depend on what
  else the machine runs, and the speed-up they imply for 2 workers on 2 otherwise idle cores,
  2w / (w + p) (the parent shares the cores with the workers).

    .venv/bin/python benchmarks/bench_collect.py --episodes 24 --repeats 2
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

from val_lerobot.options import parse_args  # noqa: E402
from val_lerobot.datasets.collect import CollectConfig, collect  # noqa: E402


def run_once(workers: int, episodes: int, policy: str, tmp: Path, commit_every_s: float = 0.0) -> tuple[float, float, int, float, float]:
    root = tmp / f"w{workers}"
    shutil.rmtree(root, ignore_errors=True)
    cfg = parse_args(
        CollectConfig,
        [f"num_episodes={episodes}", f"workers={workers}", f"policy={policy}", f"root={root}", "repo_id=local/bench",
         f"commit_every_s={commit_every_s}"],
    )
    result = collect(cfg, progress=False)
    n = result.new_frames
    return n / result.loop_seconds, n / result.seconds, n, result.worker_cpu_seconds / n, result.parent_cpu_seconds / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=24)
    ap.add_argument("--repeats", type=int, default=2, help="runs per worker count; the best is reported")
    ap.add_argument("--policy", default="play")
    ap.add_argument("--commit-every-s", type=float, default=0.0, help="val-collect's commit_every_s")
    args = ap.parse_args()

    rows = {}
    with tempfile.TemporaryDirectory(prefix="bench_collect_") as tmp:
        for workers in (1, 2):
            runs = [run_once(workers, args.episodes, args.policy, Path(tmp), args.commit_every_s) for _ in range(args.repeats)]
            rows[workers] = max(runs)  # best of: the machine is shared
            for steady, e2e, frames, w, p in runs:
                print(
                    f"workers={workers}: {frames} frames, steady {steady:.0f} frames/s, end-to-end {e2e:.0f} frames/s, "
                    f"worker CPU {1e3 * w:.2f} ms/frame, parent CPU {1e3 * p:.2f} ms/frame"
                )
    load = os.getloadavg()
    print()
    print(f"load average during the run: {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} ({os.cpu_count()} cores)")
    print(time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
    print()
    print("| workers | steady frames/s | end-to-end frames/s | speed-up (steady) | worker CPU ms/frame | parent CPU ms/frame |")
    print("|---|---|---|---|---|---|")
    for workers, (steady, e2e, _, w, p) in rows.items():
        print(f"| {workers} | {steady:.0f} | {e2e:.0f} | {steady / rows[1][0]:.2f}x | {1e3 * w:.2f} | {1e3 * p:.2f} |")
    w, p = rows[2][3], rows[2][4]
    print()
    print(f"implied speed-up of 2 workers on 2 idle cores, 2w/(w+p): {2 * w / (w + p):.2f}x")


if __name__ == "__main__":
    main()
