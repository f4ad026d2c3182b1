"""A saved policy acts wherever its folder goes: copied alone, loaded from another working directory, or
pulled from a Hub (the local test server); its processor files load with LeRobot's factory."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import torch

from val_lerobot.constants import GOAL_IMAGE, GOAL_LATENT, OBS_IMAGE, OBS_LATENT, OBS_STATE

HUB_TOKEN = "hf_test_self_contained"


def _save_awac(run: Path, encoder: str = "vqvae") -> Path:
    """A tiny val_awac policy trained with (a path to) a tiny encoder in `run`, saved to run/model."""
    from val_lerobot.policies.awac.configuration_awac import AWACConfig
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy

    torch.manual_seed(0)
    if encoder == "vqvae":
        from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
        from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

        VQVAEPolicy(VQVAEConfig(device="cpu", first_channels=8, hidden_channels=16, residual_channels=8)).save_pretrained(
            run / "represent")
        cfg = AWACConfig(device="cpu", policy_hidden=[16], q_hidden=[16], bf16=False, vqvae_path=str(run / "represent"))
    else:
        from val_lerobot.policies.ccvae.configuration_ccvae import CCVAEConfig
        from val_lerobot.policies.ccvae.modeling_ccvae import CCVAEPolicy

        ccvae = CCVAEPolicy(CCVAEConfig(device="cpu", channels=[8, 16, 32]))
        ccvae.save_pretrained(run / "represent")
        cfg = AWACConfig(device="cpu", policy_hidden=[16], q_hidden=[16], bf16=False, ccvae_path=str(run / "represent"),
                         latent_dim=ccvae.config.goal_dim)
    AWACPolicy(cfg).save_pretrained(run / "model")
    return run / "model"


def _frames(seed: int = 0):
    g = torch.Generator().manual_seed(seed)
    return torch.rand(1, 3, 48, 48, generator=g), torch.rand(1, 3, 48, 48, generator=g)


def test_a_copied_policy_acts_alone_from_another_directory(tmp_path, monkeypatch):
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.policies.factory import make_pre_post_processors

    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    model = _save_awac(tmp_path / "runs" / "r0")
    vqvae = VQVAEPolicy.from_pretrained(tmp_path / "runs" / "r0" / "represent")
    frame, goal = _frames()
    expected = (vqvae.encode(frame), vqvae.encode(goal))
    copy = tmp_path / "robot" / "awac"
    shutil.copytree(model, copy)
    shutil.rmtree(tmp_path / "runs")  # the run dir is gone, its VQ-VAE with it
    monkeypatch.chdir(tmp_path / "robot")
    policy = AWACPolicy.from_pretrained(copy)
    assert Path(policy.config.vqvae_path) == copy / "vqvae"
    cfg = PreTrainedConfig.from_pretrained(copy)
    pre, post = make_pre_post_processors(cfg, pretrained_path=str(copy))
    batch = pre({OBS_IMAGE: frame[0], GOAL_IMAGE: goal[0], OBS_STATE: torch.zeros(4)})
    a = post(policy.select_action(batch))
    assert a.shape == (1, 4) and bool((a.abs() <= 1).all())
    torch.testing.assert_close(a, policy.select_action({OBS_LATENT: expected[0], GOAL_LATENT: expected[1]}))


def test_a_ccrig_policy_carries_its_cvae_and_its_first_frame_context(tmp_path):
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.policies.ccvae.modeling_ccvae import CCVAEPolicy

    model = _save_awac(tmp_path / "run", encoder="ccvae")
    ccvae = CCVAEPolicy.from_pretrained(tmp_path / "run" / "represent")
    copy = tmp_path / "copy"
    shutil.copytree(model, copy)
    shutil.rmtree(tmp_path / "run")
    policy = AWACPolicy.from_pretrained(copy)
    assert (copy / "ccvae" / "model.safetensors").is_file() and policy.config.vqvae_path is None
    first, goal = _frames(1)
    later, _ = _frames(2)
    policy.reset()
    policy.select_action({OBS_IMAGE: first, GOAL_IMAGE: goal})
    a = policy.select_action({OBS_IMAGE: later, GOAL_IMAGE: goal})  # encoded given the episode's first frame
    z, z_g = ccvae.encode(later, first), ccvae.encode(goal, first)
    torch.testing.assert_close(a, policy.select_action({OBS_LATENT: z, GOAL_LATENT: z_g}))


def test_val_eval_evaluates_a_copied_policy(tmp_path, monkeypatch):
    from val_lerobot.cli.eval import main

    model = _save_awac(tmp_path / "run")
    copy = tmp_path / "copied"
    shutil.copytree(model, copy)
    shutil.rmtree(tmp_path / "run")
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "eval.json"
    assert main([f"policy={copy}", "scene_seeds=[1000000]", "tasks=[open_drawer]", "episodes_per_task=1",
                 "episode_steps=2", f"out={out}"]) == 0
    report = json.loads(out.read_text())
    assert report["vqvae"] == str(copy / "vqvae") and report["summary"]["open_drawer"]["episodes"] == 1


PULL = """
import json, sys, torch
from lerobot.configs.policies import PreTrainedConfig
from lerobot.policies.factory import make_pre_post_processors
from val_lerobot.policies.awac.modeling_awac import AWACPolicy
from val_lerobot.constants import OBS_IMAGE, GOAL_IMAGE
job = json.loads(sys.argv[1])
AWACPolicy.from_pretrained(job["model"]).push_to_hub("val-test/awac")
policy = AWACPolicy.from_pretrained("val-test/awac")
pre, post = make_pre_post_processors(PreTrainedConfig.from_pretrained("val-test/awac"), pretrained_path="val-test/awac")
x = torch.load(job["x"], weights_only=True)
torch.save(post(policy.select_action(pre({OBS_IMAGE: x[0], GOAL_IMAGE: x[1]}))), job["out"])
"""


def test_a_policy_pulled_from_the_hub_acts(tmp_path):
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.testing.hub_server import LocalHub

    model = _save_awac(tmp_path / "run")
    x = torch.rand(2, 3, 48, 48, generator=torch.Generator().manual_seed(5))
    torch.save(x, tmp_path / "x.pt")
    expected = AWACPolicy.from_pretrained(model).select_action({OBS_IMAGE: x[:1], GOAL_IMAGE: x[1:]})
    hub = LocalHub(tmp_path / "hub", tokens={HUB_TOKEN}).start()
    try:
        env = {**os.environ, "HF_ENDPOINT": hub.url, "HF_HUB_OFFLINE": "0", "HF_TOKEN": HUB_TOKEN,
               "HF_HOME": str(tmp_path / "hf"), "NO_PROXY": "127.0.0.1,localhost", "no_proxy": "127.0.0.1,localhost",
               "HF_HUB_DISABLE_PROGRESS_BARS": "1", "OMP_NUM_THREADS": "1"}
        job = {"model": str(model), "x": str(tmp_path / "x.pt"), "out": str(tmp_path / "a.pt")}
        r = subprocess.run([sys.executable, "-c", PULL, json.dumps(job)], env=env, capture_output=True, text=True,
                           timeout=240, cwd=tmp_path)
        files = hub.files("val-test/awac", repo_type="model") if r.returncode == 0 else {}
    finally:
        hub.stop()
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    assert {"vqvae/model.safetensors", "policy_preprocessor.json", "policy_postprocessor.json"} <= set(files)
    torch.testing.assert_close(torch.load(tmp_path / "a.pt", weights_only=True), expected)
