"""Seconds per AWAC update for each input trunk: the paper's MLP and conv trunks over the code grid.

    .venv/bin/python benchmarks/bench_awac_trunk.py [--updates 5] [--threads 1]

`AWACUpdater.step` on bench_awac.py's fixed random batch at the paper's sizes (batch 1024,
720-d z and z_g, policy [256] x 4, twin Q [256, 256]), fp32, after two warm-up updates; the conv
variants differ in `conv_channels`. Prints a Markdown table and writes JSON to --out.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench_awac import B, fixed_batch, make_ours, time_ours  # noqa: E402

VARIANTS = {"mlp": {"trunk": "mlp"}, "conv [16, 32]": {"trunk": "conv", "conv_channels": [16, 32]},
            "conv [32, 32]": {"trunk": "conv", "conv_channels": [32, 32]},
            "conv [32, 64, 64]": {"trunk": "conv", "conv_channels": [32, 64, 64]}}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--updates", type=int, default=5, help="timed updates per variant")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", type=Path, default=ROOT / "outputs" / "bench_awac_trunk.json")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    batch = fixed_batch()
    rows = []
    for name, kw in VARIANTS.items():
        updater = make_ours(bf16=False, **kw)
        time_ours(updater, 2, batch)  # warm-up
        seconds = time_ours(updater, args.updates, batch) / args.updates
        rows.append({"variant": name, "seconds_per_update": seconds,
                     "parameters": sum(p.numel() for p in updater.policy.parameters() if p.requires_grad)})
    base = rows[0]["seconds_per_update"]
    print(f"| trunk (batch {B}, {args.threads} thread, fp32) | s / update | x mlp | trainable parameters |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['variant']} | {r['seconds_per_update']:.3f} | {r['seconds_per_update'] / base:.1f} | {r['parameters']:,} |")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"args": {k: str(v) for k, v in vars(args).items()}, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
