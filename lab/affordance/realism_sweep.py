"""Several PixelCNNs at several temperatures, judged by the same scenes' own frames, pools rolled out once.

    .venv/bin/python lab/affordance/realism_sweep.py --vqvae runs/v4/represent/model \
        --pixelcnn pc1k=runs/v4/afford/model --pixelcnn pc4k=runs/v4_4k/afford/model \
        --temperatures 1.0,0.5 --prior runs/v4/prior --pools runs/pools_v4.npz --out results/sweep.json

The judge is the product's (val_lerobot/eval/scene_frames.py, as in `val-eval affordance`): per scene a
pool of 40 play episodes and 3 expert runs per afforded task, every frame labelled by the task effects
it shows; a goal is real when a pool frame lies within eps, and shows a task when that frame does.
The pools of the development scenes (from 1,000,000) are cached in --pools, so later sweeps on the same
VQ-VAE's image size score new models without rolling them out again. Prints one line per (model, T).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch


def load_or_collect_pools(path: Path | None, scenes: int, play: int, experts: int, image_size: int):
    from val_lerobot.eval import scene_frames as F

    if path is not None and path.exists():
        data = np.load(path, allow_pickle=False)
        meta = json.loads(str(data["meta"]))
        if meta["scenes"] == scenes and meta["play"] == play and meta["experts"] == experts:
            return [F.ScenePool(scene_seed=s, tasks=meta["tasks"][i], initial_image=data[f"x0_{i}"],
                                frames=data[f"frames_{i}"], shows=data[f"shows_{i}"])
                    for i, s in enumerate(meta["seeds"])]
    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401  registers the env id
    from val_lerobot.constants import GYM_ENV_ID

    env = gym.make(GYM_ENV_ID, image_size=image_size, max_episode_steps=200)
    try:
        pools = F.collect_scene_pools(env, list(range(1_000_000, 1_000_000 + scenes)), play, experts, 0)
    finally:
        env.close()
    if path is not None:
        arrays = {}
        for i, p in enumerate(pools):
            arrays |= {f"x0_{i}": p.initial_image, f"frames_{i}": p.frames, f"shows_{i}": p.shows}
        meta = {"scenes": scenes, "play": play, "experts": experts, "seeds": [p.scene_seed for p in pools],
                "tasks": [list(p.tasks) for p in pools]}
        np.savez(path, meta=json.dumps(meta), **arrays)
    return pools


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vqvae", required=True)
    ap.add_argument("--pixelcnn", action="append", required=True, help="NAME=DIR, repeatable")
    ap.add_argument("--temperatures", default="1.0,0.5")
    ap.add_argument("--eps", type=float, default=None, help="the recipe's calibrated eps for this VQ-VAE")
    ap.add_argument("--prior", default=None, help="without --eps: calibrate eps on this prior dataset as the "
                    "recipe does (1.0 x the median consecutive-frame latent step, first 1,000 episodes)")
    ap.add_argument("--scenes", type=int, default=16)
    ap.add_argument("--play", type=int, default=40)
    ap.add_argument("--experts", type=int, default=3)
    ap.add_argument("--k", type=int, default=32)
    ap.add_argument("--pools", type=Path, default=None)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()

    from val_lerobot.eval import affordance as A
    from val_lerobot.eval import scene_frames as F
    from val_lerobot.policies import load_pretrained

    t0 = time.perf_counter()
    vq = load_pretrained(args.vqvae, "val_vqvae").eval()
    eps = args.eps
    if eps is None:
        from val_lerobot.eval.visibility import calibrate_eps

        eps = calibrate_eps(vq, args.prior, episodes=1000, scale=1.0)["eps"]
        print(f"eps {eps:.4f} (1.0 x the median consecutive-frame step of {args.prior})", flush=True)
    pools = load_or_collect_pools(args.pools, args.scenes, args.play, args.experts, vq.config.image_size)
    print(f"pools of {len(pools)} scenes ready in {time.perf_counter() - t0:.0f} s", flush=True)
    samplers = {}
    for spec in args.pixelcnn:
        name, path = spec.split("=", 1)
        pc = load_pretrained(path, "val_pixelcnn").eval()
        for t in (float(x) for x in args.temperatures.split(",")):
            samplers[f"{name} T={t:g}"] = A.pixelcnn_sampler(pc, t)
    with torch.no_grad():
        report = F.evaluate_on_scene_frames(pools, samplers, vq, args.k, eps, seed=0)
    for name, m in report["models"].items():
        shown: dict[str, int] = {}
        afforded: dict[str, int] = {}
        for row, pool in zip(m["per_scene"], pools):
            for t in pool.tasks:
                afforded[t] = afforded.get(t, 0) + 1
            for t in row["tasks_shown"]:
                shown[t] = shown.get(t, 0) + 1
        m["shown_of_afforded"] = {t: f"{shown.get(t, 0)}/{n}" for t, n in sorted(afforded.items())}
        print(f"{name:24s} precision {m['precision']:.3f} coverage {m['coverage']:.3f} real {m['real']:.3f} "
              f"nearest {m['nearest_eps']:.2f} eps  {m['shown_of_afforded']}", flush=True)
    report["args"] = {k: str(v) for k, v in vars(args).items()}
    report["seconds"] = time.perf_counter() - t0
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
