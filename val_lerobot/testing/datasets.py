"""Helpers for dataset and val-collect tests: synthetic episodes, fake-env options, readers of a dataset folder."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from val_lerobot.constants import ENV_OBS_ENV_STATE, ENV_OBS_IMAGE, ENV_OBS_STATE
from val_lerobot.rollout import Episode
from val_lerobot.testing.fake_env import FAKE_ENV_ID, FAKE_ENV_STATE_NAMES



def synthetic_episode(rng, num_steps, scene_seed, size=48, n_env=len(FAKE_ENV_STATE_NAMES)):
    """An Episode of random (incompressible) frames, as rollout() returns one."""
    n = num_steps + 1
    return Episode(
        observations={
            ENV_OBS_IMAGE: rng.integers(0, 256, (n, size, size, 3), dtype=np.uint8),
            ENV_OBS_STATE: rng.standard_normal((n, 4)).astype(np.float32),
            ENV_OBS_ENV_STATE: rng.standard_normal((n, n_env)).astype(np.float32),
        },
        actions=rng.uniform(-1, 1, (num_steps, 4)).astype(np.float32),
        rewards=rng.standard_normal(num_steps).astype(np.float32),
        terminated=False,
        truncated=True,
        scene_seed=scene_seed,
    )


def fake_args(root, num_episodes=4, **extra):
    """val-collect options for the fake env (fast, no renderer)."""
    args = {
        "env_id": FAKE_ENV_ID,
        "policy": "random",
        "num_episodes": num_episodes,
        "max_steps": 12,
        "workers": 2,
        "root": str(root),
        "repo_id": f"local/{Path(root).name}",
    }
    args.update(extra)
    return [f"{k}={v}" for k, v in args.items()]


def run_cli(args, **kw):
    """Run val-collect in a subprocess (the suite's offline/headless environment is inherited)."""
    return subprocess.run(
        [sys.executable, "-m", "val_lerobot.cli.collect", *args],
        capture_output=True, text=True, env=dict(os.environ), timeout=120, **kw
    )


def read_table(root, subdir):
    paths = sorted((Path(root) / subdir).glob("*/*.parquet"))
    return pa.concat_tables([pq.read_table(p) for p in paths])


def dataset_content(root):
    """Everything a dataset holds except the aggregated stats: data rows, episode rows, info, tasks."""
    info = json.loads((Path(root) / "meta" / "info.json").read_text())
    return {
        "data": read_table(root, "data").to_pydict(),
        "episodes": read_table(root, "meta/episodes").to_pydict(),
        "info": info,
        "tasks": pq.read_table(Path(root) / "meta" / "tasks.parquet").to_pydict(),
    }


def assert_stats_close(root_a, root_b):
    """Aggregated stats agree (re-aggregation after a trimmed commit differs in the last digits)."""
    a = json.loads((Path(root_a) / "meta" / "stats.json").read_text())
    b = json.loads((Path(root_b) / "meta" / "stats.json").read_text())
    assert a.keys() == b.keys()
    for key in a:
        for stat in a[key]:
            np.testing.assert_allclose(np.array(a[key][stat]), np.array(b[key][stat]), rtol=1e-6, atol=1e-9)
