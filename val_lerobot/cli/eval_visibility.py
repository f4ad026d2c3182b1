"""`val-eval visibility key=value ...`: pixels (and latent eps) each task's effect changes in held-out scenes."""

from __future__ import annotations

import logging
import sys

from val_lerobot.options import run_cli
from val_lerobot.eval.visibility import VisibilityConfig, run_visibility


def _run(cfg: VisibilityConfig) -> None:
    report = run_visibility(cfg)
    eps = report.get("eps")
    if eps:
        print(f"eps {eps['eps']:.4g}")
    print(f"scene version {report['scene_version']}, {report['image_size']}x{report['image_size']}, "
          f"pixels changed > {cfg.pixel_threshold}/255")
    for task, t in report["tasks"].items():
        if not t["scenes"]:
            print(f"{task:16s} no successful expert goal in {t['scenes_affording']} scenes")
            continue
        p = t["pixels_changed"]
        line = f"{task:16s} {t['scenes']:3d} scenes  pixels changed median {p['median']:6.1f}  p10 {p['p10']:6.1f}"
        if "latent_contrast_eps" in t:
            c = t["latent_contrast_eps"]
            line += (f"  latent contrast median {c['median']:.2f} eps, p10 {c['p10']:.2f}; "
                     f">= {cfg.contrast_target:g} eps in {t['fraction_at_least_target']:.0%}")
        print(line)
    print(f"report: {cfg.out_dir}/visibility.json, grid: {report['figures']['grid']}")


def main(argv: list[str] | None = None) -> int:
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(message)s")
    return run_cli(VisibilityConfig, _run, argv, prog="val-eval visibility",
                   description="How many pixels (and VQ-VAE eps) each task's effect changes: expert goal vs the "
                               "same frame with the task undone, over held-out scenes; JSON and a PNG grid.")


if __name__ == "__main__":
    sys.exit(main())
