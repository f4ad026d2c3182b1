"""Helper run in a subprocess: open LeRobotDataset(repo_id, root) and dump every frame to .npz.

usage: python load_frames.py REPO_ID OUT_DIR ROOT [ROOT ...]
A ROOT of "-" means no root: LeRobot resolves the dataset itself (its cache, HF_LEROBOT_HOME).
An empty or missing ROOT makes LeRobot download the dataset from the Hub at HF_ENDPOINT.
Writes OUT_DIR/<i>.npz per ROOT and prints one JSON line per ROOT.
"""

import json
import sys
from pathlib import Path

import numpy as np
from lerobot.datasets.lerobot_dataset import LeRobotDataset

repo_id, out_dir = sys.argv[1], Path(sys.argv[2])
out_dir.mkdir(parents=True, exist_ok=True)
for i, root in enumerate(sys.argv[3:]):
    ds = LeRobotDataset(repo_id, root=None if root == "-" else root)
    arrays: dict[str, list] = {}
    for j in range(len(ds)):
        for key, value in ds[j].items():
            if hasattr(value, "numpy"):
                arrays.setdefault(key, []).append(value.numpy())
    np.savez(out_dir / f"{i}.npz", **{k: np.stack(v) for k, v in arrays.items()})
    print(json.dumps({"frames": len(ds), "episodes": ds.num_episodes, "root": str(ds.root), "revision": ds.revision}))
