"""Contact sheets of scenes at reset: 16 training and 16 held-out scenes, at 48x48 and at a large size.

    .venv/bin/python benchmarks/scene_sheet.py --out docs/figures [--n 16] [--large 240]

Writes scenes_48.png (each 48x48 frame shown 4x, nearest neighbour: the pixels the learner gets)
and scenes_large.png (rendered at --large pixels, same camera), training seeds 0.. in the top two
rows, held-out seeds 1,000,000.. in the bottom two.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def sheet(size: int, seeds: list[int], cols: int, scale: int, pad: int = 2) -> np.ndarray:
    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.constants import ENV_OBS_IMAGE, GYM_ENV_ID

    env = gym.make(GYM_ENV_ID, image_size=size)
    try:
        ims = [env.reset(options={"scene_seed": s})[0][ENV_OBS_IMAGE] for s in seeds]
    finally:
        env.close()
    ims = [np.kron(im, np.ones((scale, scale, 1), np.uint8)) for im in ims]
    h, w, _ = ims[0].shape
    rows = (len(ims) + cols - 1) // cols
    out = np.full((rows * (h + pad) + pad, cols * (w + pad) + pad, 3), 255, np.uint8)
    for k, im in enumerate(ims):
        r, c = divmod(k, cols)
        out[pad + r * (h + pad): pad + r * (h + pad) + h, pad + c * (w + pad): pad + c * (w + pad) + w] = im
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("docs/figures"))
    ap.add_argument("--n", type=int, default=16, help="scenes per split")
    ap.add_argument("--large", type=int, default=240, help="side of the large renders (pixels)")
    args = ap.parse_args()
    from PIL import Image

    seeds = list(range(args.n)) + list(range(1_000_000, 1_000_000 + args.n))
    args.out.mkdir(parents=True, exist_ok=True)
    Image.fromarray(sheet(48, seeds, 8, 4)).save(args.out / "scenes_48.png")
    Image.fromarray(sheet(args.large, seeds, 8, 1)).save(args.out / "scenes_large.png")
    print(f"wrote {args.out / 'scenes_48.png'} and {args.out / 'scenes_large.png'}")


if __name__ == "__main__":
    main()
