"""How well does each PixelCNN predict the frames of play trajectories in scenes it never saw?

    .venv/bin/python lab/headline/pixelcnn_heldout.py --vqvae runs/models/vqvae/represent/model \\
        --pixelcnn small1k=runs/models/pixelcnn_small/afford/model small4k=runs/pixelcnn_small4k/afford/model \\
        --heldout runs/heldout_play --train runs/models/val/prior [--pairs 4096] [--json F]

The test set is a play dataset collected in held-out scenes (`val-collect split=heldout`): every
(first frame, later frame) pair of one of its trajectories is what the PixelCNN models, p(z_t | z_0).
Per model it reports the mean negative log-likelihood of `--pairs` such pairs, drawn once with a
fixed seed so every model sees the same ones, in bits per code, on the held-out data and (with
`--train`) on the same number of pairs from a training dataset. The gap between the two is how much
the model has memorised its training scenes. Frames are encoded once per dataset by the VQ-VAE
(the latent cache beside each dataset, as training builds it).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import time
from pathlib import Path

import torch


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vqvae", type=Path, required=True, help="the VQ-VAE model folder the PixelCNNs were trained on")
    ap.add_argument("--pixelcnn", nargs="+", required=True, metavar="NAME=DIR", help="PixelCNN model folders, named")
    ap.add_argument("--heldout", type=Path, required=True, help="a play dataset of held-out scenes (val-collect split=heldout)")
    ap.add_argument("--train", type=Path, default=None, help="a training dataset to compare with (the 1,000-episode prior)")
    ap.add_argument("--pairs", type=int, default=4096, help="(first frame, frame) pairs drawn per dataset")
    ap.add_argument("--seed", type=int, default=0, help="seed of the pair draw")
    ap.add_argument("--json", type=Path, default=Path("outputs/pixelcnn_heldout.json"))
    args = ap.parse_args()

    from val_lerobot.datasets.latent_cache import build_latent_cache
    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
    from val_lerobot.policies.vqvae.modeling_vqvae import load_vqvae
    from val_lerobot.recipes.phases.afford import pair_nll_bits

    torch.set_num_threads(1)
    t0 = time.perf_counter()
    vqvae = load_vqvae(str(args.vqvae)).eval()
    datasets = {"heldout": args.heldout} | ({"train": args.train} if args.train else {})
    draws = {}
    for name, root in datasets.items():
        latents = build_latent_cache(root, vqvae)
        gen = torch.Generator().manual_seed(args.seed)
        rows = torch.randint(len(latents), (args.pairs,), generator=gen)
        draws[name] = (latents, rows)
        print(f"{name}: {root}, {len(latents)} frames, {int(latents.episode_index.max()) + 1} episodes")

    results = {}
    for spec in args.pixelcnn:
        label, path = spec.split("=", 1)
        policy = PixelCNNPolicy.from_pretrained(path).eval()
        results[label] = {"path": path} | {f"{name}_nll_bits": pair_nll_bits(policy, latents, rows)
                                          for name, (latents, rows) in draws.items()}
        print(label, {k: round(v, 3) for k, v in results[label].items() if k != "path"})

    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({
        "commit": commit, "vqvae": str(args.vqvae), "pairs": args.pairs, "seed": args.seed,
        "datasets": {k: str(v) for k, v in datasets.items()}, "models": results,
        "seconds": round(time.perf_counter() - t0, 1),
    }, indent=2))
    print(f"wrote {args.json} ({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
