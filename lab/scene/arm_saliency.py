"""Pixel-space proxy of the latent contrast: a task effect's image change vs one play step's.

The reward's eps is calibrated as the median latent step between consecutive prior frames, and the
arm moves in nearly every step; a task's effect must stand out against that. This measures, without
a VQ-VAE, the L2 norm (of [0, 1] pixel values over the 48x48x3 image) of
  - consecutive-frame differences in scripted play (median over steps): the eps proxy;
  - goal minus undone images of each task (`val-eval visibility`'s pairs): the contrast proxy;
and prints contrast / step per task (median and fraction >= 1.5).

    python lab/scene/arm_saliency.py --scenes 20 --play 20
"""

import argparse
import json

import gymnasium as gym
import numpy as np

import val_lerobot.sim  # noqa: F401
from val_lerobot.constants import ENV_OBS_IMAGE, GYM_ENV_ID
from val_lerobot.datasets.collect import make_policy, policy_seed
from val_lerobot.eval.goals import scene_tasks
from val_lerobot.eval.visibility import undone_pairs
from val_lerobot.rollout import rollout
from val_lerobot.sim.splits import TRAIN_SEEDS


def l2(a, b):
    return float(np.linalg.norm((a.astype(np.float32) - b.astype(np.float32)) / 255.0))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", type=int, default=20)
    ap.add_argument("--play", type=int, default=20)
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    env = gym.make(GYM_ENV_ID, image_size=48, max_episode_steps=200)
    steps = []
    for k in range(a.play):
        scene = TRAIN_SEEDS.start + k
        pol = make_policy("play", env.unwrapped, policy_seed(0, scene), None)
        ep = rollout(env, pol, pol.episode_length, scene)
        imgs = ep.images
        steps += [l2(x, y) for x, y in zip(imgs[1:], imgs[:-1])]
    step = float(np.median(steps))
    report = {"step_l2_median": step, "tasks": {}}
    for task in ("open_drawer", "close_drawer", "press_button", "lift_object", "place_in_box", "place_in_drawer"):
        seeds = [s for s in range(1_000_000, 1_000_400) if task in scene_tasks(env, s)][: a.scenes]
        pairs = undone_pairs(env, task, seeds)
        c = np.array([l2(p.goal, p.undone) for p in pairs]) / step
        report["tasks"][task] = {"median": float(np.median(c)), "p10": float(np.percentile(c, 10)),
                                 "frac_ge_1.5": float((c >= 1.5).mean()), "n": len(c)}
        print(f"{task:16s} contrast/step median {np.median(c):.2f} p10 {np.percentile(c, 10):.2f} "
              f">=1.5: {(c >= 1.5).mean():.0%} (n={len(c)})", flush=True)
    print(f"play step L2 median {step:.3f}")
    if a.out:
        open(a.out, "w").write(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
