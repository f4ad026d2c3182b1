"""Does the PixelCNN find the drawer-open frames among those practice actually visited?

    .venv/bin/python lab/headline/visited_density.py runs/headline_expl/online/val-open_drawer-seed0 ... \\
        --vqvae runs/models/vqvae/represent/model --pixelcnn global800=runs/models/vqvae/afford/model \\
        [spatial800=runs/models/pixelcnn_spatial/afford/model ...] [--top 0.1] [--json F]

Per run directory (a VQ-VAE run with an online phase in one sim scene whose state has the handle
drawer): every frame of its practice episodes is re-encoded and scored by each PixelCNN's
log-likelihood log p(codes_t | codes_0) given the scene's first frame. Among the frames that
differ from the first by more than `--moved` eps (something happened), the table gives the share
with the drawer open past the success line, overall and among the `--top` most likely frames.
If the affordance model knew that drawers open, its most likely frames would be drawer-open ones
more often than the visited frames overall.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from practice_goals import _frames, _image, drawer_opening_column
from val_lerobot import constants as K
from val_lerobot.eval.affordance import to_tensor


@torch.no_grad()
def frame_nll(pixelcnn, codes: torch.Tensor, codes_0: torch.Tensor, batch: int = 128) -> torch.Tensor:
    """-log p(codes_t | codes_0) in nats per frame, for codes (N, G, G) given one first frame's (1, G, G)."""
    grid_0 = pixelcnn.vqvae.indices_to_grid(codes_0)
    out = []
    for i in range(0, len(codes), batch):
        c = codes[i : i + batch]
        logits = pixelcnn.model(c, grid_0.expand(len(c), -1, -1, -1)).float()
        out.append(F.cross_entropy(logits, c, reduction="none").sum((1, 2)))
    return torch.cat(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--vqvae", type=Path, required=True, help="the runs' VQ-VAE model folder")
    ap.add_argument("--pixelcnn", nargs="+", required=True, metavar="NAME=DIR", help="PixelCNN model folders, named")
    ap.add_argument("--moved", type=float, default=1.5, help="frames further than this many eps from the first count")
    ap.add_argument("--top", type=float, default=0.1, help="share of the most likely moved frames looked at")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()

    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
    from val_lerobot.policies.vqvae.modeling_vqvae import load_vqvae
    from val_lerobot.sim.tasks import DRAWER_OPEN

    torch.set_num_threads(1)
    vqvae = load_vqvae(str(args.vqvae)).eval()
    models = {name: PixelCNNPolicy.from_pretrained(path).eval()
              for name, path in (spec.split("=", 1) for spec in args.pixelcnn)}
    out: dict = {"moved_eps": args.moved, "top": args.top, "runs": {}}
    print("| run | moved frames | drawer open among them | " + " | ".join(
        f"open among the {args.top:.0%} most likely, {n}" for n in models) + " |")
    print("|---|---|---|" + "---|" * len(models))
    for run in args.runs:
        root = run / "online" / "experience"
        eps = json.loads((run / "online" / "DONE.json").read_text())["epsilon"]
        df = _frames(root).sort_values(["episode_index", "frame_index"])
        column = drawer_opening_column(root)
        if column is None:
            raise SystemExit(f"{run}: its scene state has no handle drawer")
        opened = np.stack(df[K.OBS_ENV_STATE].to_numpy())[:, column] >= DRAWER_OPEN
        x = to_tensor(np.stack([_image(c) for c in df[K.OBS_IMAGE]]))
        with torch.no_grad():
            codes = torch.cat([vqvae.encode_indices(x[i : i + 256]) for i in range(0, len(x), 256)]).long()
        first = codes[np.flatnonzero(df["frame_index"].to_numpy() == 0)[:1]]
        z, z_0 = vqvae.indices_to_latent(codes), vqvae.indices_to_latent(first)
        moved = ((z - z_0).norm(dim=1) / eps > args.moved).numpy()
        row = {"frames": len(codes), "moved": int(moved.sum()), "open_moved": float(opened[moved].mean()), "top_open": {}}
        for name, model in models.items():
            nll = frame_nll(model, codes, first).numpy()[moved]
            top = np.argsort(nll)[: max(1, int(args.top * moved.sum()))]
            row["top_open"][name] = float(opened[moved][top].mean())
        out["runs"][str(run)] = row
        print(f"| `{run.name}` | {row['moved']} of {row['frames']} | {row['open_moved']:.2f} | "
              + " | ".join(f"{v:.2f}" for v in row["top_open"].values()) + " |")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
