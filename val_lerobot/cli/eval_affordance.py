"""`python -m val_lerobot.cli.eval_affordance key=value ...`: representation and affordance metrics."""

from __future__ import annotations

import logging
import sys

from val_lerobot.options import run_cli
from val_lerobot.eval.affordance_report import AffordanceEvalConfig, run_affordance_eval


def _run(cfg: AffordanceEvalConfig) -> None:
    report = run_affordance_eval(cfg)
    scale = report["latent_scale"]
    print(f"eps {report['affordance']['eps']:.3f}; median outcome distance within a scene "
          f"{scale['median_distance_within_scene']:.3f}, across scenes {scale['median_distance_across_scenes']:.3f}")
    for name, m in report["affordance"]["models"].items():
        print(f"{name:22s} precision {m['precision']:.3f}  coverage {m['coverage']:.3f}  "
              f"median nearest outcome {m['nearest_eps']:.2f} eps")
    if "affordance_scene_frames" in report:
        print("judged by each scene's own frames (a goal shows a task when its nearest real frame, within eps, does):")
        for name, m in report["affordance_scene_frames"]["models"].items():
            print(f"{name:22s} precision {m['precision']:.3f}  coverage {m['coverage']:.3f}  real {m['real']:.3f}  "
                  f"median nearest frame {m['nearest_eps']:.2f} eps")
    print(f"report: {cfg.out_dir}/report.json")


def main(argv: list[str] | None = None) -> int:
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(message)s")
    return run_cli(AffordanceEvalConfig, _run, argv, prog="val-eval-affordance",
                   description="VQ-VAE reconstruction, PixelCNN NLL and affordance precision/coverage "
                               "on held-out scenes, with PNG grids.")


if __name__ == "__main__":
    sys.exit(main())
