"""Can the learner tell which of the PixelCNN's goals a held-out scene can reach, without an oracle?

    .venv/bin/python lab/headline/goal_filter.py --vqvae runs/models/vqvae/represent/model \\
        --pixelcnn runs/models/vqvae/afford/model --policy runs/headline/offline/val-seed0/offline/model \\
        --eps 2.044 [--goal-frame home|at_object] [--scenes 16] [--k 64] [--keep 8] [--temperature 1] [--json F]

Per held-out scene, `--k` goals from the PixelCNN given the first frame, and the scripted experts'
outcomes of every task the scene affords (the reachable outcomes, as goal_quality.py; `--goal-frame
at_object` takes them with the hand where the task left it, as evaluation's goal images). Each goal
is scored by criteria the learner has without the simulator:

- `value`: the offline critic's V(z_0, z_g) = min_i Q_i(z_0, mu(z_0, z_g), z_g), its estimate of
  how soon the goal is reached from the scene's start;
- `consistency`: -||z_g - E(D(z_g))||, how nearly the VQ-VAE maps the decoded goal back onto itself
  (a goal that is a possible image re-encodes to itself);
- `random`: no filter, the reference.

For each criterion the `--keep` best of the `--k` goals per scene are kept; the table gives their
precision at eps (fraction within eps of a reachable outcome), the median distance to the nearest
outcome in eps, and the Spearman correlation of the criterion with that distance over all goals
(negative: a higher score means a nearer outcome). `projected` replaces every goal by E(D(z_g)).
`oracle` keeps the goals nearest an outcome (the best any filter could do); `the first frame itself`
is the reference every useful goal must beat; the last row is no filter but the goals' distance from
the scene's first frame (in its "median" column).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch
from goal_quality import heldout_outcomes


def spearman(x: torch.Tensor, y: torch.Tensor) -> float:
    rx, ry = x.argsort().argsort().float(), y.argsort().argsort().float()
    return float(torch.corrcoef(torch.stack([rx, ry]))[0, 1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vqvae", type=Path, required=True, help="the VQ-VAE model folder")
    ap.add_argument("--pixelcnn", type=Path, required=True, help="the PixelCNN model folder")
    ap.add_argument("--policy", type=Path, required=True, help="an AWAC model folder (its critic scores the goals)")
    ap.add_argument("--eps", type=float, required=True, help="the reward's eps on this VQ-VAE")
    ap.add_argument("--scenes", type=int, default=16, help="consecutive held-out scenes from seed 1,000,000")
    ap.add_argument("--experts", type=int, default=3, help="expert runs per task and scene")
    ap.add_argument("--goal-frame", choices=["home", "at_object"], default="home",
                    help="the outcome frame of an expert run: its hand back home, or left at the object (evaluation's goals)")
    ap.add_argument("--k", type=int, default=64, help="goals sampled per scene")
    ap.add_argument("--keep", type=int, default=8, help="goals kept per scene by each filter")
    ap.add_argument("--temperature", type=float, default=1.0, help="PixelCNN sampling temperature")
    ap.add_argument("--json", type=Path, default=Path("outputs/goal_filter.json"))
    args = ap.parse_args()

    from val_lerobot.eval import affordance as A
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
    from val_lerobot.policies.vqvae.modeling_vqvae import load_vqvae

    torch.set_num_threads(1)
    t0 = time.perf_counter()
    vqvae = load_vqvae(str(args.vqvae)).eval()
    pixelcnn = PixelCNNPolicy.from_pretrained(str(args.pixelcnn)).eval()
    policy = AWACPolicy.from_pretrained(str(args.policy)).eval()
    scenes = heldout_outcomes(vqvae.config.image_size, args.scenes, args.experts, args.goal_frame)

    rows: dict[str, dict[str, list]] = {}
    with torch.no_grad():
        x0 = A.to_tensor(np.stack([s.initial_image for s in scenes]))
        z0 = vqvae.encode(x0)
        goals = A.pixelcnn_sampler(pixelcnn, args.temperature)(x0, args.k, 0).view(len(scenes), args.k, -1)
        for i, s in enumerate(scenes):
            g = goals[i]
            outcomes = {t: vqvae.encode(A.to_tensor(f)) for t, f in s.outcomes.items()}
            nearest = A.nearest_outcome(g, outcomes) / args.eps
            proj = vqvae.encode(vqvae.decode(g).clamp(0, 1))
            with policy.autocast():  # state() is in the compute dtype (bf16 where native)
                st = policy.state(z0[i].expand(len(g), -1), g)
                mu, _ = policy.pi(st)
                value = policy.q(st, mu).min(dim=0).values.float()
            scores = {
                "random": -torch.arange(len(g)).float(),
                "value": value,
                "consistency": -(g - proj).norm(dim=1),
                "oracle": -nearest,
            }
            for name, score in scores.items():
                top = score.argsort(descending=True)[: args.keep]
                r = rows.setdefault(name, {"nearest": [], "rho": []})
                r["nearest"].append(nearest[top])
                r["rho"].append(spearman(score, nearest) if name != "random" else float("nan"))
            references = {  # rows with no score to rank by: every goal's distance, no Spearman
                "projected": A.nearest_outcome(proj, outcomes) / args.eps,
                "the first frame itself (change nothing)": A.nearest_outcome(z0[i : i + 1], outcomes) / args.eps,
                "distance from the first frame / eps": (g - z0[i]).norm(dim=1) / args.eps,
            }
            for name, d in references.items():
                r = rows.setdefault(name, {"nearest": [], "rho": []})
                r["nearest"].append(d)
                r["rho"].append(float("nan"))

    table = []
    print(f"{len(scenes)} held-out scenes, {args.k} goals each (T = {args.temperature:g}), {args.keep} kept per filter; "
          f"outcomes: the experts' {args.goal_frame} frames")
    print("| goals | precision at eps | median nearest outcome / eps | Spearman(score, nearest) |\n|---|---|---|---|")
    for name, r in rows.items():
        d = torch.cat(r["nearest"])
        rho = float(np.nanmean(r["rho"])) if not all(np.isnan(r["rho"])) else float("nan")
        row = {"goals": name, "precision": float((d <= 1).float().mean()), "median_nearest_eps": float(d.median()),
               "spearman": rho}
        table.append(row)
        print(f"| {name} | {row['precision']:.3f} | {row['median_nearest_eps']:.2f} | {rho:.2f} |")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"args": {k: str(v) for k, v in vars(args).items()},
                                     "scenes": [s.scene_seed for s in scenes], "rows": table,
                                     "wall_s": time.perf_counter() - t0}, indent=2) + "\n")
    print(f"wrote {args.json} ({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
