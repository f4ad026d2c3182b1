"""Time LeRobot's CLIs spend building their argument parser, with and without draccus's per-class source
cache (val_lerobot/draccus_help.py), in one process, the two alternated round by round.

    .venv/bin/python benchmarks/bench_lerobot_cli.py [--rounds 3] [--out FILE.json]

For the config of `lerobot-train`, `lerobot-record` and `lerobot-eval` (with every plugin of this
environment registered, ours included), the median over --rounds of parsing a short command line:
  - draccus as it comes: the source of a config class is re-read for each of its options;
  - cached: what LeRobot's CLIs do once a val_lerobot plugin is imported.
The result is checked to be the same config both ways.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

COMMANDS = {
    "lerobot-train": ("lerobot.configs.train", "TrainPipelineConfig",
                      ["--policy.type=val_vqvae", "--policy.device=cpu", "--policy.push_to_hub=false",
                       "--dataset.repo_id=local/play", "--steps=2"]),
    "lerobot-record": ("lerobot.scripts.lerobot_record", "RecordConfig",
                       ["--robot.type=val_sim_sawyer", "--teleop.type=val_scripted", "--dataset.repo_id=local/play",
                        "--dataset.single_task=play"]),
    "lerobot-eval": ("lerobot.configs.eval", "EvalPipelineConfig",
                     ["--env.type=val_sawyer", "--policy.type=val_awac", "--policy.device=cpu"]),
}

TIME_STAMPED = {"output_dir"}
"""Options whose default is made from the clock when the config is built (lerobot-eval's output_dir)."""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()

    import importlib
    import inspect
    import logging
    import os
    import platform

    import draccus
    from draccus.wrappers import docstring
    from lerobot.utils.import_utils import register_third_party_plugins

    logging.disable(logging.WARNING)  # LeRobot's "device not available" lines, once per parse
    register_third_party_plugins()
    import val_lerobot.policies  # noqa: F401  (in case the plugin distributions are not installed)
    import val_lerobot.robots  # noqa: F401
    import val_lerobot.sim.lerobot_env  # noqa: F401
    import val_lerobot.teleoperators  # noqa: F401
    from val_lerobot.draccus_help import _SourceCachingInspect

    def parse(cls, argv, cached: bool):
        docstring.inspect = _SourceCachingInspect() if cached else inspect  # a new cache: nothing carried over
        t = time.perf_counter()
        cfg = draccus.argparsing.ArgumentParser(cls, config_path=None).parse_args(argv)
        return time.perf_counter() - t, cfg

    results = {}
    for name, (module, attr, argv) in COMMANDS.items():
        cls = getattr(importlib.import_module(module), attr)
        times = {"uncached": [], "cached": []}
        for _ in range(args.rounds):
            t_plain, a = parse(cls, argv, cached=False)
            t_cached, b = parse(cls, argv, cached=True)
            ea, eb = draccus.encode(a), draccus.encode(b)
            differ = sorted(k for k in ea if ea[k] != eb.get(k) and k not in TIME_STAMPED)
            assert not differ, f"{name}: the two parsers disagree on {differ}"
            times["uncached"].append(t_plain)
            times["cached"].append(t_cached)
        med = {k: statistics.median(v) for k, v in times.items()}
        results[name] = {**{f"{k}_s": round(v, 3) for k, v in med.items()}, "speedup": round(med["uncached"] / med["cached"], 1)}
        print(f"{name}: parser {med['uncached']:.2f} s as draccus comes -> {med['cached']:.2f} s cached "
              f"({results[name]['speedup']}x), median of {args.rounds}")
    docstring.inspect = _SourceCachingInspect()
    meta = {"rounds": args.rounds, "python": platform.python_version(), "draccus": getattr(draccus, "__version__", "?"),
            "machine": f"{platform.machine()} {os.cpu_count()} cpus", "load_avg_1m": round(os.getloadavg()[0], 2)}
    print(f"{meta['machine']}, load average {meta['load_avg_1m']}")
    if args.out:
        args.out.write_text(json.dumps({"results": results, **meta}, indent=2) + "\n")


if __name__ == "__main__":
    main()
