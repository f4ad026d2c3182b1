"""How near the outcomes a held-out scene affords do a PixelCNN's goals land, per model and temperature?

    .venv/bin/python lab/headline/goal_quality.py --vqvae runs/models/vqvae/represent/model \\
        --pixelcnn global800=runs/models/pixelcnn/afford/model spatial800=runs/models/pixelcnn_spatial/afford/model \\
        --temperatures 1,0.5,0.25 --eps 2.044 [--goal-frame home|at_object] [--scenes 16] [--experts 3] [--json F]

The scripted experts' final frames of every task possible in `--scenes` held-out scenes are the
reachable outcomes (val_lerobot/eval/affordance.py, as `val-eval-affordance` collects them, once
for all models; `--goal-frame at_object`: with the hand where the task left it, as evaluation's goal
images). Per model: the test NLL of those outcomes given the scene's first frame; per model and
temperature: precision and coverage at eps, and the median distance of the goals to
their scene's nearest outcome, in eps. The references are the first frame itself ("change
nothing") and codes drawn from their marginal over these outcomes (val-eval-affordance fits it on
training-scene frames instead, so this one is a little kinder). A grid of decoded goals per model and temperature
is written beside the JSON.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch


def heldout_outcomes(image_size: int, num_scenes: int, experts: int, goal_frame: str) -> list:
    """SceneOutcomes of the first `num_scenes` held-out scenes that some expert succeeded in."""
    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401  registers the env id
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.eval import affordance as A

    env = gym.make(GYM_ENV_ID, image_size=image_size, max_episode_steps=200)
    try:
        scenes = A.collect_scene_outcomes(env, list(range(1_000_000, 1_000_000 + num_scenes)), experts,
                                          goal_frame=goal_frame)
    finally:
        env.close()
    scenes = [s for s in scenes if s.outcomes]
    if not scenes:
        raise SystemExit("no held-out scene had a successful expert run: nothing to measure against")
    return scenes


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vqvae", type=Path, required=True, help="the VQ-VAE model folder the PixelCNNs were trained on")
    ap.add_argument("--pixelcnn", nargs="+", required=True, metavar="NAME=DIR", help="PixelCNN model folders, named")
    ap.add_argument("--temperatures", default="1,0.5,0.25", help="sampling temperatures, comma-separated")
    ap.add_argument("--eps", type=float, required=True, help="the reward's eps on this VQ-VAE (a run's online/DONE.json)")
    ap.add_argument("--scenes", type=int, default=16, help="consecutive held-out scenes from seed 1,000,000")
    ap.add_argument("--experts", type=int, default=3, help="expert runs per task and scene")
    ap.add_argument("--goal-frame", choices=["home", "at_object"], default="home",
                    help="the outcome frame of an expert run: its hand back home, or left at the object (evaluation's goals)")
    ap.add_argument("--k", type=int, default=32, help="goals per scene")
    ap.add_argument("--json", type=Path, default=Path("outputs/goal_quality.json"))
    args = ap.parse_args()

    from val_lerobot.eval import affordance as A
    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
    from val_lerobot.policies.vqvae.modeling_vqvae import load_vqvae

    torch.set_num_threads(1)
    t0 = time.perf_counter()
    models = dict(spec.split("=", 1) for spec in args.pixelcnn)
    temperatures = [float(t) for t in args.temperatures.split(",")]
    vqvae = load_vqvae(str(args.vqvae)).eval()
    scenes = heldout_outcomes(vqvae.config.image_size, args.scenes, args.experts, args.goal_frame)
    c0 = torch.cat([vqvae.encode_indices(A.to_tensor(s.initial_image[None])).expand(
        sum(len(f) for f in s.outcomes.values()), -1, -1) for s in scenes])
    ct = torch.cat([vqvae.encode_indices(A.to_tensor(np.concatenate(list(s.outcomes.values())))) for s in scenes])
    same = float((c0 == ct).float().mean())

    samplers: dict[str, A.Sampler] = {"first frame": A.initial_frame_sampler(vqvae),
                                      "marginal codes": A.marginal_sampler(vqvae, ct)}
    nll = {}
    for name, path in models.items():
        pixelcnn = PixelCNNPolicy.from_pretrained(path).eval()
        nll[name] = A.nll_bits_per_code(pixelcnn, c0, ct)
        for t in temperatures:
            samplers[f"{name} T={t:g}"] = A.pixelcnn_sampler(pixelcnn, t)
    kept: dict[str, torch.Tensor] = {}
    report = A.evaluate_affordances(scenes, samplers, vqvae, args.k, args.eps, keep_samples=kept)
    rows = [{"sampler": name, "precision": m["precision"], "coverage": m["coverage"], "nearest_eps": m["nearest_eps"]}
            for name, m in report["models"].items()]

    print(f"{len(scenes)} held-out scenes, {len(ct)} expert outcomes; codes equal to the first frame's: {same:.1%}")
    print("| model | test NLL (bits per code) |\n|---|---|")
    for name, v in nll.items():
        print(f"| {name} | {v:.2f} |")
    print("\n| sampler | precision at eps | coverage | median nearest outcome / eps |\n|---|---|---|---|")
    for r in rows:
        print(f"| {r['sampler']} | {r['precision']:.3f} | {r['coverage']:.3f} | {r['nearest_eps']:.2f} |")

    args.json.parent.mkdir(parents=True, exist_ok=True)
    grid = args.json.with_suffix(".png")
    decoded = {name: vqvae.decode(z) for name, z in kept.items() if name != "first frame"}
    A.affordance_grid(np.stack([s.initial_image for s in scenes]), A.decoded_blocks(decoded, len(scenes), 2), grid)
    args.json.write_text(json.dumps({
        "args": {k: str(v) for k, v in vars(args).items()}, "eps": args.eps, "scenes": [s.scene_seed for s in scenes],
        "outcomes": len(ct), "codes_equal_to_first_frame": same, "test_nll_bits_per_code": nll, "samplers": rows,
        "grid": str(grid), "wall_s": time.perf_counter() - t0}, indent=2) + "\n")
    print(f"wrote {args.json} and {grid}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
