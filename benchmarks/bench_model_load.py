"""Time to load a saved model folder, as val-train / val-eval load one, and its config alone two ways.

    .venv/bin/python benchmarks/bench_model_load.py [MODEL_FOLDER ...] [--rounds 7] [--out FILE.json]

Without folders it saves a default-size model of each of our types (an AWAC policy holding its VQ-VAE,
a PixelCNN holding its VQ-VAE, a VQ-VAE) into a temporary folder first. Per folder, the median over
--rounds of:
  - config, ours:    `read_config` (config.json decoded into its config class);
  - config, LeRobot: `PreTrainedConfig.from_pretrained` (what LeRobot's CLIs call; the same object);
  - model:           `load_pretrained`, the whole load (config, weights, the VQ-VAE inside it).
One thread; the first load of each kind (imports, file cache) is not counted.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import torch


def _default_models(root: Path) -> list[Path]:
    from lerobot.policies.factory import make_policy_config

    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    vqvae = VQVAEPolicy(make_policy_config("val_vqvae", device="cpu"))
    vqvae.save_pretrained(root / "vqvae")
    pixelcnn = PixelCNNPolicy(make_policy_config("val_pixelcnn", device="cpu", vqvae_path=str(root / "vqvae")))
    pixelcnn.save_pretrained(root / "pixelcnn")
    awac = AWACPolicy(make_policy_config("val_awac", device="cpu", vqvae_path=str(root / "vqvae"),
                                         latent_dim=vqvae.config.latent_dim))
    awac.encoder()  # loads the VQ-VAE, so the saved folder holds its copy
    awac.save_pretrained(root / "awac")
    return [root / "awac", root / "pixelcnn", root / "vqvae"]


def _median_s(fn, rounds: int) -> float:
    fn()  # warm: imports, file cache
    times = []
    for _ in range(rounds):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", nargs="*", type=Path)
    p.add_argument("--rounds", type=int, default=7)
    p.add_argument("--out", type=Path)
    args = p.parse_args(argv)
    torch.set_num_threads(1)

    from lerobot.configs.policies import PreTrainedConfig

    from val_lerobot.policies.common.checkpoint import read_config
    from val_lerobot.policies.loading import load_pretrained

    with tempfile.TemporaryDirectory() as tmp:
        folders = args.folders or _default_models(Path(tmp))
        rows = []
        for folder in folders:
            kind = read_config(folder).type
            row = {"folder": str(folder) if args.folders else folder.name, "type": kind,
                   "config_ours_s": _median_s(lambda: read_config(folder), args.rounds),
                   "config_lerobot_s": _median_s(lambda: PreTrainedConfig.from_pretrained(folder), args.rounds),
                   "model_s": _median_s(lambda: load_pretrained(str(folder), kind), args.rounds)}
            rows.append(row)
            print(f"{row['folder']} ({kind}): config {row['config_ours_s'] * 1e3:.1f} ms (LeRobot's loader "
                  f"{row['config_lerobot_s'] * 1e3:.0f} ms), whole model {row['model_s'] * 1e3:.0f} ms")
    result = {"rounds": args.rounds, "torch": torch.__version__, "models": rows}
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
