"""How near a perfect affordance model could get: other expert runs of the same tasks, scored as samples.

    .venv/bin/python lab/affordance/oracle_spread.py --vqvae runs/v4/represent/model --eps 1.311

`val-eval affordance` scores a sampler by whether its goals land within eps of an expert outcome
(3 expert runs per task, noise seeds 0-2, hand at the object). A sampler that draws from the true
distribution of outcomes would propose other runs of the same experts. This script draws them (noise
seeds 100 on, `--runs` per task) and scores them against the seed-0-2 outcomes exactly as the samplers
are scored: precision, coverage (the fraction of afforded tasks hit) and the median distance to the
nearest outcome, in eps. If the oracle itself stays far from 1.0, the metric's eps is tighter than the
spread of real outcomes, and no model can meet a coverage target at that eps.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vqvae", required=True)
    ap.add_argument("--eps", type=float, required=True)
    ap.add_argument("--scenes", type=int, default=16)
    ap.add_argument("--runs", type=int, default=10, help="oracle expert runs per task")
    ap.add_argument("--out", default=None, help="write the figures as JSON here")
    args = ap.parse_args()
    torch.set_num_threads(2)

    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.eval import affordance as A
    from val_lerobot.policies import load_pretrained

    vq = load_pretrained(args.vqvae, "val_vqvae").eval()
    env = gym.make(GYM_ENV_ID, image_size=48, max_episode_steps=200)
    seeds = list(range(1_000_000, 1_000_000 + args.scenes))
    ref = A.collect_scene_outcomes(env, seeds, 3, 0, "at_object")
    oracle = A.collect_scene_outcomes(env, seeds, args.runs, 100, "at_object")
    env.close()

    def enc(images: np.ndarray) -> torch.Tensor:
        with torch.no_grad():
            return vq.encode(A.to_tensor(images))

    rows = []
    for r, o in zip(ref, oracle):
        outcomes = {t: enc(f) for t, f in r.outcomes.items()}
        z0 = enc(r.initial_image[None])
        for t, f in o.outcomes.items():
            if t not in outcomes:
                continue
            z = enc(f)
            own = torch.cdist(z.float(), outcomes[t].float()).min(1).values / args.eps
            start = torch.cdist(outcomes[t].float(), z0.float()).squeeze(1) / args.eps
            rows.append({"scene": r.scene_seed, "task": t, "own_nearest_eps": own.tolist(),
                         "outcome_from_start_eps": start.tolist()})
        samples = torch.cat([enc(f) for f in o.outcomes.values()])
        s = A.precision_coverage(samples, outcomes, args.eps)
        rows.append({"scene": r.scene_seed, "task": "*", "precision": s["precision"], "coverage": s["coverage"],
                     "nearest_eps": s["nearest"] / args.eps, "k": len(samples)})

    summary = {"eps": args.eps, "scenes": args.scenes, "runs_per_task": args.runs, "per_task": {}}
    for t in sorted({r["task"] for r in rows if r["task"] != "*"}):
        own = np.concatenate([r["own_nearest_eps"] for r in rows if r["task"] == t])
        start = np.concatenate([r["outcome_from_start_eps"] for r in rows if r["task"] == t])
        summary["per_task"][t] = {"oracle_to_nearest_same_task_median_eps": float(np.median(own)),
                                  "within_1_eps": float((own <= 1).mean()),
                                  "outcome_from_first_frame_median_eps": float(np.median(start))}
    whole = [r for r in rows if r["task"] == "*"]
    summary["precision"] = float(np.mean([r["precision"] for r in whole]))
    summary["coverage"] = float(np.mean([r["coverage"] for r in whole]))
    summary["nearest_eps_median"] = float(np.median([r["nearest_eps"] for r in whole]))
    print(json.dumps(summary, indent=2))
    if args.out:
        with open(args.out, "w") as f:
            json.dump({"summary": summary, "rows": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
