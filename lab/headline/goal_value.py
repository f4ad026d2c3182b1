"""Which imagined goals does practice reach: those the critic values, or those that look real?

    .venv/bin/python lab/headline/goal_value.py runs/ps/0-1000000 ... --policy runs/hl4/offline/val-seed0/offline/model \\
        --vqvae runs/hl4/models/vqvae/represent/model [--pools runs/pools_v4.npz] [--json F]

For every practice episode of the given runs (VQ-VAE runs with an online phase): the goal it chased
(its stored latent), the value the given policy's critics put on that goal from the episode's first
frame, V(z_0, z_g) = min_i Q_i(s, mu(s)) with s the policy's state for (z_0, z_g), the goal's distance
from the first frame, and the closest any frame of the episode came to it (both in the run's eps).
Reported over all episodes: Spearman correlations of V with those distances, and the episodes split
at V's quartiles: median distances and how many came within eps. If the top quartile by V comes
markedly nearer its goals than the rest, and not only by being nearer the first frame, a value
filter on the goal pool is worth a practice run.

With `--pools` (the scene-frame pools of `lab/affordance/realism_sweep.py`: the development scenes from
1,000,000, each with its play and expert frames), each goal's distance to the nearest real frame of its
episode's scene is measured too, and the episodes are split into goals within eps of a real frame
("real", the scene-frame judge's test) and the rest, with the goals within eps of the first frame apart
("trivial": reached at the start): does a real goal get reached more often?
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch
from practice_goals import practice_episodes

from val_lerobot.policies import load_pretrained
from val_lerobot.policies.awac.modeling_awac import AWACPolicy
from val_lerobot.rl.latent_space import VQLatents
from val_lerobot.rl.practice import encode_episode


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    rx, ry = x.argsort().argsort(), y.argsort().argsort()
    return float(np.corrcoef(rx, ry)[0, 1])


def scene_frames(pools: Path, space: VQLatents) -> dict[int, torch.Tensor]:
    """Latents of every pool frame, per scene seed (pool i is scene 1,000,000 + i)."""
    data = np.load(pools)
    meta = json.loads(str(data["meta"]))
    out = {}
    with torch.no_grad():
        for i, seed in enumerate(meta["seeds"]):
            out[int(seed)] = torch.cat([encode_episode(space, data[f"frames_{i}"][j:j + 512])
                                        for j in range(0, len(data[f"frames_{i}"]), 512)])
    return out


def episodes(run: Path, space: VQLatents, policy: AWACPolicy, eps: float,
             frames: dict[int, torch.Tensor] | None = None) -> list[dict]:
    rows = []
    with torch.no_grad():
        for ep, z, goal, d in practice_episodes(run, space, eps):
            with policy.autocast():
                s = policy.state(z[:1], goal[None])
                mu, _ = policy.pi(s)
                value = float(policy.q(s, mu).min(dim=0).values.float())
            scene = int(ep["scene.seed"].iloc[0])
            real = (float(torch.cdist(goal[None], frames[scene]).min()) / eps
                    if frames is not None and scene in frames else None)
            rows.append({"run": run.name, "scene": scene, "value": value, "first": float(d[0]),
                         "closest": float(d.min()), "reached": bool(d[1:].min() <= 1.0), "nearest_real": real})
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--policy", type=Path, required=True, help="the policy whose critics score the goals")
    ap.add_argument("--vqvae", type=Path, required=True)
    ap.add_argument("--pools", type=Path, help="scene-frame pools (.npz) of the runs' scenes")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    torch.set_num_threads(1)
    space = VQLatents(load_pretrained(str(args.vqvae), "val_vqvae").eval())
    policy = AWACPolicy.from_pretrained(str(args.policy)).eval()
    frames = scene_frames(args.pools, space) if args.pools else None
    rows = []
    for run in args.runs:
        eps = json.loads((run / "online" / "DONE.json").read_text())["epsilon"]
        rows += episodes(run, space, policy, eps, frames)
    v = np.array([r["value"] for r in rows])
    first = np.array([r["first"] for r in rows])
    closest = np.array([r["closest"] for r in rows])
    reached = np.array([r["reached"] for r in rows])
    progress = first - closest
    print(f"{len(rows)} practice episodes from {len(args.runs)} runs")
    print(f"Spearman(V, distance from the first frame) {spearman(v, first):+.2f}; (V, closest) {spearman(v, closest):+.2f}; "
          f"(V, progress = first - closest) {spearman(v, progress):+.2f}")
    print("| V quartile | episodes | median V | goal from the first frame (eps) | closest along the episode | progress | within eps |")
    print("|---|---|---|---|---|---|---|")
    edges = np.quantile(v, [0, 0.25, 0.5, 0.75, 1.0])
    table = []
    for q in range(4):
        m = (v >= edges[q]) & ((v < edges[q + 1]) if q < 3 else (v <= edges[q + 1]))
        row = {"quartile": q + 1, "episodes": int(m.sum()), "value": float(np.median(v[m])),
               "first": float(np.median(first[m])), "closest": float(np.median(closest[m])),
               "progress": float(np.median(progress[m])), "reached": int(reached[m].sum())}
        table.append(row)
        print(f"| {q + 1} (lowest first) | {row['episodes']} | {row['value']:.1f} | {row['first']:.2f} | {row['closest']:.2f} "
              f"| {row['progress']:.2f} | {row['reached']} |")
    realism = []
    judged = [r for r in rows if r["nearest_real"] is not None]
    if judged:
        print(f"| goal | episodes | goal from the first frame | closest along the episode | progress | within eps |")
        print("|---|---|---|---|---|---|")
        for name, keep in (("trivial (within eps of the first frame)", lambda r: r["first"] <= 1.0),
                           ("real (within eps of a frame of its scene), not trivial",
                            lambda r: r["first"] > 1.0 and r["nearest_real"] <= 1.0),
                           ("not real, not trivial", lambda r: r["first"] > 1.0 and r["nearest_real"] > 1.0)):
            part = [r for r in judged if keep(r)]
            if not part:
                continue
            f, c = np.array([r["first"] for r in part]), np.array([r["closest"] for r in part])
            row = {"goals": name, "episodes": len(part), "first": float(np.median(f)), "closest": float(np.median(c)),
                   "progress": float(np.median(f - c)), "reached": int(sum(r["reached"] for r in part))}
            realism.append(row)
            print(f"| {name} | {row['episodes']} | {row['first']:.2f} | {row['closest']:.2f} | {row['progress']:.2f} "
                  f"| {row['reached']} |")
    if args.json:
        args.json.write_text(json.dumps({"args": {k: str(x) for k, x in vars(args).items()}, "quartiles": table,
                                         "realism": realism,
                                         "spearman": {"first": spearman(v, first), "closest": spearman(v, closest),
                                                      "progress": spearman(v, progress)},
                                         "episodes": rows}, indent=1))
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
