"""Controls for the effect probe (lab/affordance/effects.py): does it tell goals that show a task from noise?

    .venv/bin/python lab/affordance/judge_controls.py --vqvae runs/v4/represent/model \
        --pixelcnn runs/v4_pc/afford/model --prior runs/v4/prior

Fits the probe on 60,000 prior frames, then scores, over 16 held-out scenes (1,000,000 on) at K = 32:
the PixelCNN's goals (raw, and decoded then re-encoded), codes drawn from their marginal over the
scenes' first frames, and each scene's first frame with a fraction of its code cells replaced by random
codes (scene-consistent noise). Prints one line per sampler (lab/notes/affordance-v4-judges.md).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
import effects as E  # noqa: E402  (lab/affordance/effects.py)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vqvae", required=True)
    ap.add_argument("--pixelcnn", required=True)
    ap.add_argument("--prior", required=True)
    ap.add_argument("--scenes", type=int, default=16)
    args = ap.parse_args()
    torch.set_num_threads(2)

    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.constants import ENV_OBS_IMAGE, GYM_ENV_ID
    from val_lerobot.eval import affordance as A
    from val_lerobot.policies import load_pretrained
    from val_lerobot.sim.tasks import TASK_NAMES

    vq = load_pretrained(args.vqvae, "val_vqvae").eval()
    pc = load_pretrained(args.pixelcnn, "val_pixelcnn").eval()
    probe, _ = E.probe_from_prior(args.prior, vq, TASK_NAMES)
    env = gym.make(GYM_ENV_ID, image_size=48, max_episode_steps=200)
    first, afforded = [], []
    for s in range(1_000_000, 1_000_000 + args.scenes):
        obs, info = env.reset(options={"scene_seed": s})
        first.append(obs[ENV_OBS_IMAGE])
        afforded.append(info["tasks"])
    env.close()
    x0 = A.to_tensor(np.stack(first))
    g = torch.Generator().manual_seed(0)
    with torch.no_grad():
        c0 = vq.encode_indices(x0)
        z0 = vq.indices_to_latent(c0)
        goals = pc.sample_goals(x0, num_samples=32, seed=0)["z"]
        samplers = {"pixelcnn": goals, "pixelcnn decoded + re-encoded": vq.encode(vq.decode(goals).clamp(0, 1)),
                    "marginal codes": A.marginal_sampler(vq, c0)(x0, 32, 0)}
        for frac in (0.05, 0.1, 0.2, 0.3, 0.5):
            c = c0.repeat_interleave(32, 0).clone()
            m = torch.rand(c.shape, generator=g) < frac
            c[m] = torch.randint(0, vq.config.num_embeddings, (int(m.sum()),), generator=g)
            samplers[f"first frame, {frac:.0%} of cells random"] = vq.indices_to_latent(c)
        for name, z in samplers.items():
            r = E.evaluate_effects(probe, {name: z}, afforded, list(range(args.scenes)), z0)[name]
            print(f"{name:36s} precision {r['precision']:.3f} coverage {r['coverage']:.3f} "
                  f"(own scene {r['in_scene']:.2f}; any scene {r['precision_any_scene']:.3f} / {r['coverage_any_scene']:.3f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
