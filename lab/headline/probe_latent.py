"""How much of a scene's true state can be read from the VQ-VAE latent in scenes never trained on.

    .venv/bin/python lab/headline/probe_latent.py --data runs/oracle/prior \
        --vqvae runs/oracle/vq/represent/model --scenes 200,400,800 --trunk mlp,conv

The policy and the critics see only the latent z, so whatever they need (where the handle is, how far
the drawer is open) must be readable from z, and readable in a *new* scene. This regresses the scene's
true state (oracle_state.py's features, each standardized) on z with the policy's own input layers
(`--trunk mlp`: the paper's flat MLP; `conv`: AWAC's GridTrunk over the code grid; `ridge`: linear)
trained on the frames of the first N prior scenes, and reports R^2 on the frames of held-out prior
scenes (the last `--test-fraction` of the episodes, one scene each): 1 is perfect, 0 is no better
than the mean. Train R^2 far above test R^2 means the probe memorised scenes; a test R^2 that grows
with N says more prior scenes would help.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import torch
from torch import nn

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from oracle_state import LAYOUT, MOVING, Features, state_features, write_result  # noqa: E402

from val_lerobot import constants as K  # noqa: E402

NAMES = ["ee_x", "ee_y", "ee_z", "gripper", *MOVING, *LAYOUT]
"""Columns of oracle_state.state_features, in order."""
REPORTED = ["ee_x", "ee_z", "handle_drawer_present", "handle_drawer_x", "handle_drawer_yaw",
            "handle_drawer_opening", "button_x", "button_drawer_opening", "object_y"]
"""The columns the summary prints (all are in the JSON)."""


def r_squared(pred: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """Per-column 1 - MSE / Var(y): (N, F), (N, F) -> (F,)."""
    return 1.0 - ((pred - y) ** 2).mean(0) / y.var(0).clamp(min=1e-9)


def make_probe(trunk: str, latent_dim: int, outputs: int) -> nn.Module:
    """The policy's input layers (AWAC's, per `trunk`) and a linear read-out of `outputs` numbers."""
    from val_lerobot.policies.awac.configuration_awac import AWACConfig
    from val_lerobot.policies.awac.modeling_awac import make_trunk

    # The probe reads z alone; AWAC's trunk reads [z, z_g], so a config of half the width is built.
    config = AWACConfig(device="cpu", latent_dim=latent_dim // 2, trunk=trunk)
    grid, width = make_trunk(config), config.trunk_width
    layers = [] if grid is None else [grid]
    layers += [nn.Linear(width, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(), nn.Linear(256, outputs)]
    return nn.Sequential(*layers)


def fit_ridge(x: torch.Tensor, y: torch.Tensor, lam: float = 1.0):
    xb = torch.cat([x, torch.ones(len(x), 1)], 1).double()
    w = torch.linalg.solve(xb.T @ xb + lam * torch.eye(xb.shape[1], dtype=torch.double), xb.T @ y.double())
    return lambda q: (torch.cat([q, torch.ones(len(q), 1)], 1).double() @ w).float()


def fit_net(trunk: str, x: torch.Tensor, y: torch.Tensor, steps: int, batch: int, seed: int):
    torch.manual_seed(seed)
    # Note: the latent is doubled ([z, z] as [z, z_g]) so the probe is exactly AWAC's trunk on its input.
    net = make_probe(trunk, 2 * x.shape[1], y.shape[1])
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    gen = torch.Generator().manual_seed(seed)
    for _ in range(steps):
        i = torch.randint(0, len(x), (batch,), generator=gen)
        loss = ((net(torch.cat([x[i], x[i]], 1)) - y[i]) ** 2).mean()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
    net.eval()

    @torch.no_grad()
    def predict(q: torch.Tensor) -> torch.Tensor:
        return torch.cat([net(torch.cat([q[j : j + 4096]] * 2, 1)) for j in range(0, len(q), 4096)])

    return predict


def main() -> int:
    from val_lerobot.datasets.frames import load_frames
    from val_lerobot.policies import load_pretrained

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, required=True, help="a prior dataset collected by val-collect")
    ap.add_argument("--vqvae", required=True, help="a val_vqvae checkpoint")
    ap.add_argument("--scenes", default="200,400,800", help="train on the first N prior scenes, for each N")
    ap.add_argument("--trunk", default="mlp,conv", help="probes: mlp, conv (AWAC's trunks), ridge")
    ap.add_argument("--test-fraction", type=float, default=0.2, help="the last episodes, held out")
    ap.add_argument("--steps", type=int, default=3000, help="Adam steps per network probe")
    ap.add_argument("--batch-size", type=int, default=256)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, default=Path("outputs/probe_latent.json"))
    args = ap.parse_args()
    torch.set_num_threads(1)
    t0 = time.perf_counter()
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()

    frames = load_frames(args.data, vector_keys=(K.OBS_STATE, K.OBS_ENV_STATE))
    z = Features("vqvae", load_pretrained(args.vqvae, "val_vqvae").eval()).of_frames(frames)
    y = torch.from_numpy(state_features(frames.vectors[K.OBS_STATE], frames.vectors[K.OBS_ENV_STATE]))
    y = (y - y.mean(0)) / y.std(0).clamp(min=1e-6)
    episodes = np.unique(frames.episode_index)
    n_test = max(1, int(round(args.test_fraction * len(episodes))))
    test_eps = episodes[-n_test:]
    test = torch.from_numpy(np.isin(frames.episode_index, test_eps))
    print(f"{len(z)} frames of {len(episodes)} scenes; {n_test} held out ({int(test.sum())} frames)", flush=True)
    results = []
    for n in sorted(int(s) for s in args.scenes.split(",")):
        if n > len(episodes) - n_test:
            raise SystemExit(f"--scenes {n}: only {len(episodes) - n_test} scenes are left for training")
        train = torch.from_numpy(np.isin(frames.episode_index, episodes[:n]))
        for trunk in args.trunk.split(","):
            t = time.perf_counter()
            if trunk == "ridge":
                predict = fit_ridge(z[train], y[train])
            else:
                predict = fit_net(trunk, z[train], y[train], args.steps, args.batch_size, args.seed)
            r2_test = r_squared(predict(z[test]), y[test])
            sub = train.nonzero().squeeze(1)[: int(test.sum())]
            r2_train = r_squared(predict(z[sub]), y[sub])
            row = {"scenes": n, "trunk": trunk, "seconds": time.perf_counter() - t,
                   "r2_test": dict(zip(NAMES, map(float, r2_test))), "r2_train": dict(zip(NAMES, map(float, r2_train)))}
            results.append(row)
            print(f"{n:5d} scenes, {trunk:5s} ({row['seconds']:.0f} s): test R2 "
                  + ", ".join(f"{k} {row['r2_test'][k]:.2f}" for k in REPORTED)
                  + f"  | train R2 handle_drawer_x {row['r2_train']['handle_drawer_x']:.2f}", flush=True)
    out = {"command": " ".join(sys.argv), "commit": commit, "frames": len(z), "scenes": len(episodes),
           "test_scenes": n_test, "args": {k: str(v) for k, v in vars(args).items()}, "results": results,
           "seconds": time.perf_counter() - t0}
    write_result(args.json, out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
