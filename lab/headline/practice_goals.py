"""How far practice episodes get from the affordance goals they chase, and how typical those goals are.

    .venv/bin/python lab/headline/practice_goals.py runs/headline_expl/online/val-open_drawer-seed{0,1,2} \\
        --prior runs/models/val/prior --vqvae runs/models/vqvae/represent/model

Per run directory (a VQ-VAE run with an online phase): every practice episode of its experience
dataset is re-encoded, and the goal's distance in eps units is taken from the first frame, the last
frame and the closest frame along the episode (medians over the episodes), with how many episodes
came within eps of their goal at some frame and, where the scene state has the handle drawer, how
many had it open past the success line at some frame, at the last, and at the frame closest to the
goal. Each goal's nearest prior frame is measured too, against the same for prior frames (their
nearest frame in another episode), which says whether the goals are outliers in the latent. eps is the run's own (its
online/DONE.json).
"""

from __future__ import annotations

import argparse
import glob
import io
import json
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from PIL import Image

from val_lerobot import constants as K
from val_lerobot.datasets.latent_cache import load_latent_cache
from val_lerobot.policies import load_pretrained
from val_lerobot.rl.latent_space import VQLatents
from val_lerobot.rl.practice import encode_episode


def _frames(root: Path) -> pd.DataFrame:
    return pd.concat([pd.read_parquet(f) for f in sorted(glob.glob(str(root / "data" / "*" / "*.parquet")))])


def _image(cell: dict) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(cell["bytes"])).convert("RGB"))


def nearest(queries: torch.Tensor, z: torch.Tensor, skip: tuple[np.ndarray, np.ndarray] | None = None) -> torch.Tensor:
    """Distance from each query to its nearest row of z; skip=(episode of each row of z, episode of each
    query) leaves out the rows of the query's own episode."""
    d = torch.cdist(queries, z)
    if skip is not None:
        episode, own = skip
        d[torch.from_numpy(episode[None, :] == own[:, None])] = float("inf")
    return d.min(1).values


def drawer_opening_column(root: Path) -> int | None:
    """Index of handle_drawer_opening in the dataset's environment state (sim runs), or None."""
    names = json.loads((root / "meta" / "info.json").read_text())["features"].get(K.OBS_ENV_STATE, {}).get("names") or []
    return names.index("handle_drawer_opening") if "handle_drawer_opening" in names else None


def practice_episodes(run: Path, space: VQLatents, eps: float):
    """Per practice episode of a run: (its frames' rows, latents z (T+1, D), its goal (D,), the distance of
    every frame from the goal in eps units)."""
    df = _frames(run / "online" / "experience")
    with torch.no_grad():
        for _, ep in df.groupby("episode_index"):
            ep = ep.sort_values("frame_index")
            z = encode_episode(space, np.stack([_image(c) for c in ep[K.OBS_IMAGE]]))
            goal = torch.tensor(np.asarray(ep[K.GOAL_LATENT].iloc[0]), dtype=torch.float32)
            yield ep, z, goal, torch.linalg.vector_norm(z - goal, dim=1) / eps


def practice_distances(run: Path, space: VQLatents, eps: float) -> dict:
    from val_lerobot.sim.tasks import DRAWER_OPEN

    opening = drawer_opening_column(run / "online" / "experience")
    first, last, closest, goals, open_any, open_end, open_closest = [], [], [], [], 0, 0, 0
    with torch.no_grad():
        for ep, z, goal, d in practice_episodes(run, space, eps):
            first.append(float(d[0]))
            last.append(float(d[-1]))
            closest.append(float(d.min()))
            goals.append(goal)
            if opening is not None:
                o = np.stack(ep[K.OBS_ENV_STATE].to_numpy())[:, opening]
                open_any += bool(o.max() >= DRAWER_OPEN)
                open_end += bool(o[-1] >= DRAWER_OPEN)
                open_closest += bool(o[int(d.argmin())] >= DRAWER_OPEN)
    out = {"episodes": len(first), "first": float(np.median(first)), "last": float(np.median(last)),
           "closest": float(np.median(closest)), "closest_min": float(min(closest)),
           "came_within_eps": int(sum(c <= 1.0 for c in closest)), "goals": torch.stack(goals)}
    if opening is not None:  # the drawer past the success line at some frame / at the last frame
        out.update(drawer_open_any=open_any, drawer_open_end=open_end, drawer_open_closest=open_closest)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--prior", type=Path, required=True, help="the prior dataset (its latent cache beside it)")
    ap.add_argument("--vqvae", type=Path, required=True, help="the runs' VQ-VAE model folder")
    ap.add_argument("--reference-frames", type=int, default=300, help="prior frames for the nearest-frame baseline")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()

    space = VQLatents(load_pretrained(str(args.vqvae), "val_vqvae").eval())
    cache = load_latent_cache(args.prior, space.vqvae)
    z, episode = cache.z().float(), cache.episode_index.numpy()
    pick = torch.randint(len(z), (args.reference_frames,), generator=torch.Generator().manual_seed(0))
    eps0 = json.loads((args.runs[0] / "online" / "DONE.json").read_text())["epsilon"]
    baseline = nearest(z[pick], z, (episode, episode[pick.numpy()])) / eps0
    out = {"prior_nearest_other_episode": float(baseline.median()), "eps": eps0, "runs": {}}
    print(f"prior frames: nearest frame of another episode, median {out['prior_nearest_other_episode']:.2f} eps "
          f"(eps {eps0:.3f}, the first run's)")
    print("| run | goal / eps from the first frame | from the last frame | closest along the episode (min) "
          "| episodes within eps at some frame | drawer open at some frame / at the end / at the frame closest to the goal "
          "| goal's nearest prior frame / eps |")
    print("|---|---|---|---|---|---|---|")
    for run in args.runs:
        eps = json.loads((run / "online" / "DONE.json").read_text())["epsilon"]
        r = practice_distances(run, space, eps)
        r["goal_nearest_prior"] = float((nearest(r.pop("goals"), z) / eps).median())
        out["runs"][str(run)] = r
        drawer = (f"{r['drawer_open_any']} / {r['drawer_open_end']} / {r['drawer_open_closest']}"
                  if "drawer_open_any" in r else "-")
        print(f"| `{run.name}` | {r['first']:.2f} | {r['last']:.2f} | {r['closest']:.2f} ({r['closest_min']:.2f}) "
              f"| {r['came_within_eps']} of {r['episodes']} | {drawer} | {r['goal_nearest_prior']:.2f} |")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
