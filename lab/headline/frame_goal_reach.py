"""Can the offline policy reach real frames of a scene, or only the experts' outcomes?

    .venv/bin/python lab/headline/frame_goal_reach.py --policy runs/hl4/offline/val-seed0/offline/model \\
        --vqvae runs/hl4/models/vqvae/represent/model --pools runs/pools_v4.npz --scenes 1000000,1000003 \\
        [--pixelcnn runs/hl4/models/vqvae/afford/model] [--goals 24] [--eps 2.341] [--json F]

Per development scene, goals are frames of that scene's pool (lab/affordance/realism_sweep.py: 40 play
episodes and 3 expert runs per afforded task, each frame labelled by the task effects it shows), drawn
at random among those more than 1 eps from the scene's first frame, in two groups: frames that show a
task's effect and frames that show none. The policy acts deterministically from the recipe's start
noise (0.03 m), stopping at its first frame within eps of the goal, as in evaluation; reported per group:
how many episodes stopped there, and the median closest distance. Expert goals reached within eps in
34-50 of 50 episodes (the button's; lab/headline/eval_goal_reach.py) against 0 of 264 imagined goals
(lab/headline/goal_value.py): a real frame that is not an outcome says which side of that gap the
imprecision of an imagined goal falls on.

With `--pixelcnn`, three more groups per scene from that model's samples given the first frame (those
more than 1 eps from it): the samples as drawn, re-encoded (z -> E(D(z)), the VQ-VAE's projection of
the decoded image), and replaced by the nearest pool frame of the scene (an oracle snap: the learner
has no such frames).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch

from val_lerobot import constants as K
from val_lerobot.envs import make_sim_env
from val_lerobot.policies import load_pretrained
from val_lerobot.policies.awac.modeling_awac import AWACPolicy
from val_lerobot.rl.agent import GoalReachingAgent, images_to_tensor
from val_lerobot.rl.latent_space import VQLatents
from val_lerobot.rl.practice import encode_episode
from val_lerobot.rollout import rollout
from val_lerobot.sim.starts import hand_offset


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", type=Path, required=True)
    ap.add_argument("--vqvae", type=Path, required=True)
    ap.add_argument("--pools", type=Path, required=True)
    ap.add_argument("--scenes", default="1000000,1000003")
    ap.add_argument("--pixelcnn", type=Path, help="also imagined goals from this PixelCNN (see above)")
    ap.add_argument("--goals", type=int, default=24, help="goals per group and scene")
    ap.add_argument("--eps", type=float, default=2.341)
    ap.add_argument("--steps", type=int, default=65)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    torch.set_num_threads(1)
    vqvae = load_pretrained(str(args.vqvae), "val_vqvae").eval()
    pixelcnn = load_pretrained(str(args.pixelcnn), "val_pixelcnn").eval() if args.pixelcnn else None
    space = VQLatents(vqvae, pixelcnn)
    policy = AWACPolicy.from_pretrained(str(args.policy)).eval()
    env = make_sim_env(space.vqvae.config.image_size)
    pools = np.load(args.pools)
    seeds = json.loads(str(pools["meta"]))["seeds"]
    rows = []
    print("| scene | goal frames | episodes | stopped within eps | closest (eps, median) | goal from the first frame |")
    print("|---|---|---|---|---|---|")
    for scene in (int(s) for s in args.scenes.split(",")):
        i = seeds.index(scene)
        frames, shows = pools[f"frames_{i}"], pools[f"shows_{i}"]
        obs, _ = env.reset(options={"scene_seed": scene})
        with torch.no_grad():
            z0 = encode_episode(space, np.asarray(obs[K.ENV_OBS_IMAGE])[None])[0]
            z = torch.cat([encode_episode(space, frames[j:j + 512]) for j in range(0, len(frames), 512)])
        far = (torch.linalg.vector_norm(z - z0, dim=1) / args.eps > 1.0).numpy()
        rng = np.random.default_rng(scene)
        groups = {}
        for group, mask in (("showing a task's effect", far & shows.any(1)), ("showing none", far & ~shows.any(1))):
            groups[group] = z[rng.choice(np.flatnonzero(mask), size=min(args.goals, int(mask.sum())), replace=False)]
        if pixelcnn is not None:
            img = images_to_tensor(np.asarray(obs[K.ENV_OBS_IMAGE]))[None]
            with torch.no_grad():
                g = space.sample_goals(img, 4 * args.goals, seed=scene)
                g = g[torch.linalg.vector_norm(g - z0, dim=1) / args.eps > 1.0][: args.goals]
                groups["imagined"] = g
                groups["imagined, re-encoded"] = space.encode(space.decode(g).clamp(0, 1))
                groups["imagined, nearest real frame"] = z[torch.cdist(g, z).argmin(1)]
        for group, goals in groups.items():
            stopped, closest, first = 0, [], []
            for k, goal in enumerate(goals):
                agent = GoalReachingAgent(policy, space, goal, deterministic=True, stop_within=args.eps)
                ep = rollout(env, agent, args.steps, scene, hand_offset=hand_offset(0.03, scene, k))
                with torch.no_grad():
                    d = torch.linalg.vector_norm(encode_episode(space, ep.images) - goal, dim=1) / args.eps
                stopped += agent.stop_step is not None
                closest.append(float(d[1:].min()))
                first.append(float(d[0]))
            row = {"scene": scene, "goals": group, "episodes": len(goals), "stopped": stopped,
                   "closest": float(np.median(closest)), "first": float(np.median(first))}
            rows.append(row)
            print(f"| {scene} | {group} | {row['episodes']} | {stopped} | {row['closest']:.2f} | {row['first']:.2f} |", flush=True)
    env.close()
    if args.json:
        args.json.write_text(json.dumps({"args": {k: str(v) for k, v in vars(args).items()}, "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
