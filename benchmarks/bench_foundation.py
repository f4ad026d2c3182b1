"""The foundation issue's figures in one run: simulator speed on one core and val-collect scaling.

    .venv/bin/python benchmarks/bench_foundation.py [--episodes 24] [--out outputs/bench_foundation.json]

Runs benchmarks/bench_sim.py (env steps/s with 48x48 rendering on one core, physics-only steps/s,
render-only frames/s, overhead ratio) in its own process (it pins itself to one core), then
times val-collect with 1 and 2 workers (benchmarks/bench_collect.py's `run_once`, best of 2),
and prints every figure against its target.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, HERE / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)  # type: ignore[union-attr]
    return mod


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=24, help="val-collect episodes per timed run")
    ap.add_argument("--repeats", type=int, default=2, help="val-collect runs per worker count (best counts)")
    ap.add_argument("--out", type=Path, default=Path("outputs/bench_foundation.json"))
    args = ap.parse_args()

    with tempfile.TemporaryDirectory(prefix="bench_foundation_") as tmp:
        sim_json = Path(tmp) / "sim.json"
        subprocess.run([sys.executable, str(HERE / "bench_sim.py"), "--out", str(sim_json)], check=True)
        sim = json.loads(sim_json.read_text())["median"]
        collect = _load("bench_collect")
        best = {}
        for workers in (1, 2):
            runs = [collect.run_once(workers, args.episodes, "play", Path(tmp)) for _ in range(args.repeats)]
            best[workers] = max(runs)  # (steady frames/s, end-to-end frames/s, frames, worker s/frame, parent s/frame)
    speedup = best[2][0] / best[1][0]
    rows = [
        ("env control steps/s, 48x48 rendering, one core", sim["env_steps_per_s"], ">= 150", sim["env_steps_per_s"] >= 150),
        ("physics-only steps/s", sim["physics_steps_per_s"], "", None),
        ("render-only frames/s", sim["render_frames_per_s"], "", None),
        ("overhead ratio env / (physics + render)", sim["overhead_ratio"], "<= 1.25", sim["overhead_ratio"] <= 1.25),
        ("val-collect frames/s, 1 worker", round(best[1][0]), "", None),
        ("val-collect frames/s, 2 workers", round(best[2][0]), "", None),
        ("val-collect speed-up, 2 workers / 1", round(speedup, 2), ">= 1.8", speedup >= 1.8),
    ]
    load = os.getloadavg()
    print(f"\n{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, load average {load[0]:.1f}/{load[1]:.1f}/{load[2]:.1f}, "
          f"{os.cpu_count()} cores\n")
    print("| figure | value | target | met |\n|---|---|---|---|")
    for name, value, target, met in rows:
        print(f"| {name} | {value} | {target} | {'' if met is None else ('yes' if met else 'no')} |")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"rows": [dict(zip(("figure", "value", "target", "met"), r)) for r in rows],
                                    "sim": sim, "load_average": load}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
