"""Helper run in a subprocess: open LeRobotDataset(repo_id[, root]) and dump every frame to .npz.

usage: python load_frames.py REPO_ID OUT.npz [ROOT]
With no ROOT, LeRobot resolves the dataset itself (its cache, or the Hub at HF_ENDPOINT).
"""

import json
import sys

import numpy as np
from lerobot.datasets.lerobot_dataset import LeRobotDataset

repo_id, out = sys.argv[1], sys.argv[2]
root = sys.argv[3] if len(sys.argv) > 3 else None
ds = LeRobotDataset(repo_id, root=root)
arrays: dict[str, list] = {}
for i in range(len(ds)):
    for key, value in ds[i].items():
        if hasattr(value, "numpy"):
            arrays.setdefault(key, []).append(value.numpy())
np.savez(out, **{k: np.stack(v) for k, v in arrays.items()})
print(json.dumps({"frames": len(ds), "episodes": ds.num_episodes, "root": str(ds.root), "revision": ds.revision}))
