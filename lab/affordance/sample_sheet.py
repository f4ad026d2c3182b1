"""What a PixelCNN imagines, beside what the scene really shows: one row per development scene.

    .venv/bin/python lab/affordance/sample_sheet.py --vqvae runs/v4/represent/model \
        --pixelcnn runs/v4/afford/model --pools runs/pools_v4.npz --out sheet.png [--temperature 0.5]

Columns: the scene's first frame, its VQ-VAE reconstruction, 8 decoded PixelCNN goals, then for each
task the scene affords one real frame of its pool that shows the task's effect (pools from
lab/affordance/realism_sweep.py). Printed: each row's scene seed and tasks.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch
from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parent))
import realism_sweep as R  # noqa: E402  (lab/affordance/realism_sweep.py)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vqvae", required=True)
    ap.add_argument("--pixelcnn", required=True)
    ap.add_argument("--pools", type=Path, required=True)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--temperature", type=float, default=0.5)
    ap.add_argument("--scenes", type=int, default=4)
    ap.add_argument("--samples", type=int, default=8)
    args = ap.parse_args()

    from val_lerobot.eval import affordance as A
    from val_lerobot.policies import load_pretrained

    vq = load_pretrained(args.vqvae, "val_vqvae").eval()
    pc = load_pretrained(args.pixelcnn, "val_pixelcnn").eval()
    pools = R.load_or_collect_pools(args.pools, 16, 40, 3, vq.config.image_size)
    as_uint8 = lambda x: (x.clamp(0, 1).permute(0, 2, 3, 1).numpy() * 255).round().astype(np.uint8)  # noqa: E731
    width = 2 + args.samples + max(len(p.tasks) for p in pools[: args.scenes])
    rows = []
    for p in pools[: args.scenes]:
        x0 = A.to_tensor(p.initial_image[None])
        with torch.no_grad():
            goals = pc.sample_goals(x0, num_samples=args.samples, temperature=args.temperature, seed=0)["z"]
            cells = [p.initial_image, as_uint8(vq.decode(vq.encode(x0)))[0], *as_uint8(vq.decode(goals))]
        for j, _ in enumerate(p.tasks):
            shown = np.flatnonzero(p.shows[:, j])
            cells.append(p.frames[shown[len(shown) // 2]] if len(shown) else np.zeros_like(p.initial_image))
        cells += [np.zeros_like(p.initial_image)] * (width - len(cells))
        rows.append(np.concatenate(cells, axis=1))
        print(p.scene_seed, p.tasks)
    sheet = np.concatenate(rows, axis=0)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(sheet).resize((sheet.shape[1] * 2, sheet.shape[0] * 2), Image.NEAREST).save(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
