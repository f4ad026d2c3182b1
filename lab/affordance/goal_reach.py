"""How far the PixelCNN's goals lie from anything reachable: the nearest expert outcome per sample, in eps.

    .venv/bin/python lab/affordance/goal_reach.py --vqvae runs/v4/represent/model \
        --pixelcnn runs/v4_pc/afford/model --eps 1.311

Practice is rewarded only within eps of its goal, so a goal farther than eps from every reachable frame
can only teach through hindsight. Over 16 held-out scenes (1,000,000 on), 3 expert runs per task with
the hand at the object, K = 32 goals per scene, at temperatures 1, 0.5 and 0.25, raw and decoded then
re-encoded; and the first frame's distance, for scale (lab/notes/critic-clamp.md).
"""

from __future__ import annotations

import argparse

import numpy as np
import torch


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vqvae", required=True)
    ap.add_argument("--pixelcnn", required=True)
    ap.add_argument("--eps", type=float, required=True)
    ap.add_argument("--scenes", type=int, default=16)
    args = ap.parse_args()
    torch.set_num_threads(2)

    import gymnasium as gym

    import val_lerobot.sim  # noqa: F401
    from val_lerobot.constants import GYM_ENV_ID
    from val_lerobot.eval import affordance as A
    from val_lerobot.policies import load_pretrained

    vq = load_pretrained(args.vqvae, "val_vqvae").eval()
    pc = load_pretrained(args.pixelcnn, "val_pixelcnn").eval()
    env = gym.make(GYM_ENV_ID, image_size=48, max_episode_steps=200)
    scenes = A.collect_scene_outcomes(env, list(range(1_000_000, 1_000_000 + args.scenes)), 3, 0, "at_object")
    env.close()
    x0 = A.to_tensor(np.stack([s.initial_image for s in scenes]))
    with torch.no_grad():
        outcomes = [torch.cat([vq.encode(A.to_tensor(f)) for f in s.outcomes.values()]) for s in scenes]

        def report(name: str, z: torch.Tensor) -> None:
            z = z.view(len(scenes), -1, z.shape[-1])
            near = torch.cat([torch.cdist(z[i].float(), outcomes[i].float()).min(1).values for i in range(len(scenes))])
            near = near / args.eps
            print(f"{name:40s} nearest outcome: median {near.median():.2f} eps, p10 {near.quantile(0.1):.2f}, "
                  f"within 1 eps {(near < 1).float().mean():.3f}, within 1.5 eps {(near < 1.5).float().mean():.3f}")

        for t in (1.0, 0.5, 0.25):
            goals = pc.sample_goals(x0, num_samples=32, temperature=t, seed=0)["z"]
            report(f"temperature {t}", goals)
            report(f"temperature {t}, decoded + re-encoded", vq.encode(vq.decode(goals).clamp(0, 1)))
        report("first frame", vq.encode(x0))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
