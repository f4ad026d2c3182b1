"""Push and pull throughput (MB/s) of `val-dataset` against the local Hub-compatible server.

    .venv/bin/python benchmarks/bench_hub.py [--frames 600] [--image-size 128] [--repeats 3] [--out FILE.json]

Builds a synthetic LeRobotDataset v3.0 (noise images, so PNG does not compress them: ~49 KB per
128x128 frame, ~30 MB for 600 frames), starts the local server as a separate process on
127.0.0.1 (so server and client do not share a GIL), and times, in this process, with the
product functions `push_dataset` / `pull_dataset`:
  push        a first push into a new repo (one commit of every file + card, then the v3.0 tag);
  re-push     pushing the unchanged dataset again (every file skipped by its oid; only the tag);
  pull        a download into an empty folder (snapshot_download, no verification);
  verify      opening the pulled dataset with LeRobotDataset and reading two frames.
Each is repeated --repeats times (a fresh repo / folder each time); the median is reported.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=600, help="frames in the dataset (split over 10 episodes)")
    ap.add_argument("--image-size", type=int, default=128, help="square noise image size in pixels")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None, help="also write the figures as JSON here")
    args = ap.parse_args()

    work = Path(tempfile.mkdtemp(prefix="bench_hub_"))
    server = None
    try:
        server = subprocess.Popen([sys.executable, "-m", "val_lerobot.testing.hub_server", "--root",
                                   str(work / "store")], stdout=subprocess.PIPE, text=True)
        url = server.stdout.readline().strip()
        if not url.startswith("http://127.0.0.1:"):
            raise SystemExit(f"local hub did not start (got {url!r})")
        # huggingface_hub reads these at import time: set them before anything imports it.
        os.environ.update(HF_ENDPOINT=url, HF_HUB_OFFLINE="0", HF_TOKEN="hf_bench_token_local_only",
                          HF_HOME=str(work / "hf"), HF_LEROBOT_HOME=str(work / "lerobot"),
                          HF_HUB_DISABLE_PROGRESS_BARS="1", HF_HUB_DISABLE_TELEMETRY="1",
                          NO_PROXY="127.0.0.1,localhost", no_proxy="127.0.0.1,localhost")

        from val_lerobot.datasets.card import dataset_files
        from val_lerobot.datasets.hub import PullConfig, PushConfig, pull_dataset, push_dataset, verify_opens
        from val_lerobot.testing.synthetic_dataset import EpisodeSpec, SyntheticSpec, make_synthetic_dataset

        n_eps = 10
        per = max(1, args.frames // n_eps)
        spec = SyntheticSpec(repo_id="bench/hub", image_size=args.image_size, episodes=[
            EpisodeSpec("play" if i % 2 == 0 else "expert:open_drawer", scene_seed=1000 + i,
                        split="train" if i < 8 else "heldout", frames=per) for i in range(n_eps)])
        t0 = time.perf_counter()
        src = make_synthetic_dataset(work / "src", spec)
        build_s = time.perf_counter() - t0
        mb = sum(p.stat().st_size for p in dataset_files(src)) / 1e6
        quiet = lambda _msg: None  # noqa: E731

        times: dict[str, list[float]] = {"push": [], "re-push": [], "pull": [], "verify": []}
        for r in range(args.repeats):
            repo = f"bench/hub_{r}"
            t = time.perf_counter()
            push_dataset(PushConfig(repo_id=repo, root=src), log=quiet)
            times["push"].append(time.perf_counter() - t)
            t = time.perf_counter()
            push_dataset(PushConfig(repo_id=repo, root=src), log=quiet)
            times["re-push"].append(time.perf_counter() - t)
            dst = work / f"pulled_{r}"
            t = time.perf_counter()
            # verify=False: the "dataset opens" check (not TLS) is timed on its own just below
            res = pull_dataset(PullConfig(repo_id=repo, root=dst, verify=False), log=quiet)
            times["pull"].append(time.perf_counter() - t)
            t = time.perf_counter()
            verify_opens(repo, dst, res.revision, res.summary)
            times["verify"].append(time.perf_counter() - t)
            shutil.rmtree(dst)

        med = {k: statistics.median(v) for k, v in times.items()}
        result = {
            "dataset_mb": round(mb, 2), "frames": per * n_eps, "image_size": args.image_size,
            "build_s": round(build_s, 2), "repeats": args.repeats,
            "push_s": round(med["push"], 3), "push_mb_s": round(mb / med["push"], 1),
            "repush_s": round(med["re-push"], 3),
            "pull_s": round(med["pull"], 3), "pull_mb_s": round(mb / med["pull"], 1),
            "verify_s": round(med["verify"], 3), "all_s": {k: [round(x, 3) for x in v] for k, v in times.items()},
            "cpu_count": os.cpu_count(),
        }
        print(json.dumps(result, indent=2))
        print(f"\n| dataset | push | re-push (no change) | pull | verify (LeRobotDataset open) |\n|---|---|---|---|---|\n"
              f"| {mb:.1f} MB, {per * n_eps} frames {args.image_size}x{args.image_size} | "
              f"{med['push']:.2f} s = {mb / med['push']:.1f} MB/s | {med['re-push']:.2f} s | "
              f"{med['pull']:.2f} s = {mb / med['pull']:.1f} MB/s | {med['verify']:.2f} s |")
        if args.out:
            args.out.write_text(json.dumps(result, indent=2))
        return 0
    finally:
        if server is not None:
            server.terminate()
            server.wait(timeout=10)
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    raise SystemExit(main())
