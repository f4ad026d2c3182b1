"""How far evaluation's expert goals lie from the scene's first frame, and how often the agent reaches them.

    .venv/bin/python lab/headline/eval_goal_reach.py runs/ps/0-1000000 ... --vqvae runs/hl4/models/vqvae/represent/model \\
        [--policy offline|online]

The reference for lab/headline/goal_value.py: per run (a run dir whose evaluate phase ran in the
practised scene) and task, the median latent distance, in the run's eps, of the expert goal images
(`evaluate/goals_practised.npz`) from the scene's reset frame, beside how many of the policy's 50
episodes stopped within eps of their goal (`stopped`) and how many succeeded by the simulator's predicate.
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
from val_lerobot.rl.latent_space import VQLatents
from val_lerobot.rl.practice import encode_episode


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--vqvae", type=Path, required=True)
    ap.add_argument("--policy", default="offline", choices=("offline", "online"))
    args = ap.parse_args()
    torch.set_num_threads(1)
    space = VQLatents(load_pretrained(str(args.vqvae), "val_vqvae").eval())
    env = make_sim_env(space.vqvae.config.image_size)
    print("| run | task | expert goal from the first frame (eps, median) | stopped within eps | successes |")
    print("|---|---|---|---|---|")
    for run in args.runs:
        eps = json.loads((run / "online" / "DONE.json").read_text())["epsilon"]
        goals = np.load(run / "evaluate" / "goals_practised.npz")
        summary = json.loads((run / "evaluate" / "results.json").read_text())["policies"][args.policy]["practised"]["summary"]
        obs, _ = env.reset(options={"scene_seed": int(goals["scene_seed"][0])})
        with torch.no_grad():
            z = encode_episode(space, np.concatenate([np.asarray(obs[K.ENV_OBS_IMAGE])[None], goals["image"]]))
        dist = (torch.linalg.vector_norm(z[1:] - z[0], dim=1) / eps).numpy()
        for task in dict.fromkeys(goals["task"].tolist()):
            s = summary[task]
            print(f"| {run.name} | {task} | {np.median(dist[goals['task'] == task]):.2f} | {s.get('stopped', 0)} of "
                  f"{s['episodes']} | {s['successes']} |")
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
