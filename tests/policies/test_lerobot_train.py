"""Each model trains under LeRobot's own `lerobot-train` entry point, its checkpoint reloads,
and it goes to a Hub and back (push_to_hub, then from_pretrained by repo id).

A few steps on the tiny fixture dataset, on CPU; the PixelCNN gets the VQ-VAE that the first
run saved through `--policy.vqvae_path`. Everything runs in one subprocess that calls
`lerobot.scripts.lerobot_train.main` (what the `lerobot-train` script runs) with each command
line in turn, then pushes two checkpoints to the project's local Hub-compatible server
(val_lerobot.testing.hub_server, HF_ENDPOINT pointing at it): importing LeRobot costs more
than the training itself here.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from val_lerobot.constants import OBS_IMAGE

# The module fixture is built once: every test of this file goes to the same xdist worker.
pytestmark = pytest.mark.xdist_group("lerobot_train")

SMALL_ARGS = {
    "val_vqvae": ["--policy.first_channels=16", "--policy.hidden_channels=32", "--policy.residual_channels=16"],
    "val_pixelcnn": ["--policy.channels=16", "--policy.num_layers=3", "--policy.head_channels=32"],
    "val_ccvae": ["--policy.channels=[8,16,32]"],
}
DRIVER = """
import json, sys, torch
from lerobot.scripts.lerobot_train import main
job = json.loads(sys.argv[1])
for argv in job["train"]:
    sys.argv = ["lerobot-train", *argv]
    main()
from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy
from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
VQVAEPolicy.from_pretrained(job["vqvae"]).push_to_hub("val-test/vqvae")
PixelCNNPolicy.from_pretrained(job["pixelcnn"]).push_to_hub("val-test/pixelcnn")
vq = VQVAEPolicy.from_pretrained("val-test/vqvae")
pc = PixelCNNPolicy.from_pretrained("val-test/pixelcnn")
x = torch.load(job["x"], weights_only=True)
torch.save({"z": vq.encode(x), "codes": pc.sample_goals(x, num_samples=2, seed=3)["codes"]}, job["hub_out"])
"""
HUB_TOKEN = "hf_test_models_token"


def _argv(policy_type: str, dataset: Path, out: Path, extra: list[str] = ()) -> list[str]:
    return [
        "--policy.discover_packages_path=val_lerobot.policies",
        f"--policy.type={policy_type}",
        "--policy.device=cpu",
        "--policy.push_to_hub=false",
        "--dataset.repo_id=val-test/models",
        f"--dataset.root={dataset}",
        "--steps=2",
        "--batch_size=4",
        "--num_workers=0",
        "--save_freq=2",
        "--log_freq=1",
        "--wandb.enable=false",
        f"--output_dir={out}",
        *SMALL_ARGS[policy_type],
        *extra,
    ]


def _ckpt(run: Path) -> Path:
    return run / "checkpoints" / "last" / "pretrained_model"


@pytest.fixture(scope="module")
def runs(tiny_dataset, tmp_path_factory) -> dict[str, Path]:
    from val_lerobot.testing.hub_server import LocalHub

    root = tmp_path_factory.mktemp("lerobot_train")
    out = {t: root / t for t in SMALL_ARGS}
    argvs = [
        _argv("val_vqvae", tiny_dataset, out["val_vqvae"]),
        _argv("val_pixelcnn", tiny_dataset, out["val_pixelcnn"], [f"--policy.vqvae_path={_ckpt(out['val_vqvae'])}"]),
        _argv("val_ccvae", tiny_dataset, out["val_ccvae"]),
    ]
    torch.save(torch.rand(2, 3, 48, 48, generator=torch.Generator().manual_seed(0)), root / "x.pt")
    job = {"train": argvs, "vqvae": str(_ckpt(out["val_vqvae"])), "pixelcnn": str(_ckpt(out["val_pixelcnn"])),
           "x": str(root / "x.pt"), "hub_out": str(root / "hub_out.pt")}
    hub = LocalHub(root / "hub", tokens={HUB_TOKEN}).start()
    try:
        env = {**os.environ, "WANDB_MODE": "disabled", "OMP_NUM_THREADS": "1",
               "HF_ENDPOINT": hub.url, "HF_HUB_OFFLINE": "0", "HF_TOKEN": HUB_TOKEN, "HF_HOME": str(root / "hf"),
               "NO_PROXY": "127.0.0.1,localhost", "no_proxy": "127.0.0.1,localhost",
               "HF_HUB_DISABLE_PROGRESS_BARS": "1"}
        r = subprocess.run([sys.executable, "-c", DRIVER, json.dumps(job)], env=env, capture_output=True,
                           text=True, timeout=280)
        hub_files = hub.files("val-test/pixelcnn", repo_type="model") if r.returncode == 0 else {}
    finally:
        hub.stop()
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert (r.stdout + r.stderr).count("step:2 ") == 3
    for run in out.values():
        ckpt = _ckpt(run)
        assert (ckpt / "model.safetensors").is_file() and (ckpt / "config.json").is_file()
        assert not [f for f in ckpt.rglob("*") if f.suffix in (".bin", ".pt", ".pkl", ".pth")]
        assert not list(ckpt.rglob(".tmp-*"))
    return {**{t: _ckpt(run) for t, run in out.items()}, "hub_files": hub_files, "hub_out": root / "hub_out.pt",
            "x": root / "x.pt"}


def test_lerobot_train_vqvae_and_reload(runs):
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    p = VQVAEPolicy.from_pretrained(runs["val_vqvae"])
    assert p.config.hidden_channels == 32 and p.config.type == "val_vqvae"
    assert p.encode(torch.rand(2, 3, 48, 48)).shape == (2, 720)


def test_lerobot_train_pixelcnn_with_a_trained_vqvae_and_reload(runs):
    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    ckpt = runs["val_pixelcnn"]
    assert (ckpt / "vqvae" / "model.safetensors").is_file()
    p = PixelCNNPolicy.from_pretrained(ckpt)
    assert p.config.num_layers == 3
    vq = VQVAEPolicy.from_pretrained(runs["val_vqvae"])
    x = torch.rand(2, 3, 48, 48)
    assert torch.equal(p.vqvae.encode(x), vq.encode(x))  # the frozen VQ-VAE came through unchanged
    goals = p.sample_goals(x, num_samples=2, seed=0)
    assert goals["codes"].shape == (4, 12, 12) and goals["z"].shape == (4, 720)


def test_lerobot_train_ccvae_and_reload(runs):
    from val_lerobot.policies.ccvae.modeling_ccvae import CCVAEPolicy

    p = CCVAEPolicy.from_pretrained(runs["val_ccvae"])
    assert tuple(p.config.channels) == (8, 16, 32)
    loss, _ = p.forward({OBS_IMAGE: torch.rand(2, 2, 3, 48, 48)})
    assert torch.isfinite(loss)


def test_models_go_to_the_hub_and_back(runs):
    from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    files = set(runs["hub_files"])
    assert {"config.json", "model.safetensors", "vqvae/config.json", "vqvae/model.safetensors"} <= files
    assert not [f for f in files if f.endswith((".bin", ".pt", ".pkl", ".pth"))]
    got = torch.load(runs["hub_out"], weights_only=True)
    x = torch.load(runs["x"], weights_only=True)
    vq = VQVAEPolicy.from_pretrained(runs["val_vqvae"])
    pc = PixelCNNPolicy.from_pretrained(runs["val_pixelcnn"])
    assert torch.equal(got["z"], vq.encode(x))
    assert torch.equal(got["codes"], pc.sample_goals(x, num_samples=2, seed=3)["codes"])
