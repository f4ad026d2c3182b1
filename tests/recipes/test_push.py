"""`val-train push`: a run's models go to the Hub with model cards, and what is pulled acts."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import torch
import yaml

HUB_TOKEN = "hf_test_push_token"
DRIVER = """
import json, sys, torch
from val_lerobot.cli.train import main
from val_lerobot.constants import GOAL_IMAGE, OBS_IMAGE
job = json.loads(sys.argv[1])
assert main(["push", f"run_dir={job['run']}", "repo_id=val-test/tiny", "license=cc-by-4.0"]) == 0
from val_lerobot.policies.awac.modeling_awac import AWACPolicy
policy = AWACPolicy.from_pretrained("val-test/tiny-offline")
x = torch.rand(2, 3, 48, 48)
print("ACTION", policy.select_action({OBS_IMAGE: x[:1], GOAL_IMAGE: x[1:]}).shape)
"""


def _tiny_run(run: Path) -> Path:
    from val_lerobot.policies.awac.configuration_awac import AWACConfig
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    torch.manual_seed(0)
    run.mkdir(parents=True)
    (run / "config.yaml").write_text(yaml.safe_dump({"name": "smoke", "seed": 4, "data": {"num_episodes": 6, "image_size": 48}}))
    VQVAEPolicy(VQVAEConfig(device="cpu", first_channels=8, hidden_channels=16, residual_channels=8)).save_pretrained(
        run / "represent" / "model")
    AWACPolicy(AWACConfig(device="cpu", policy_hidden=[16], q_hidden=[16], bf16=False,
                          vqvae_path=str(run / "represent" / "model"))).save_pretrained(run / "offline" / "model")
    for phase, extra in (("represent", {"steps": 3}), ("offline", {"updates": 5, "final": {"loss_q": 0.25}})):
        (run / phase / "DONE.json").write_text(json.dumps({"model": str(run / phase / "model"), **extra}))
    (run / "afford").mkdir()  # not finished: skipped
    return run


def test_push_puts_each_finished_model_on_the_hub_with_a_card(tmp_path):
    from val_lerobot.testing.hub_server import LocalHub

    run = _tiny_run(tmp_path / "runs" / "tiny")
    hub = LocalHub(tmp_path / "hub", tokens={HUB_TOKEN}).start()
    try:
        env = {**os.environ, "HF_ENDPOINT": hub.url, "HF_HUB_OFFLINE": "0", "HF_TOKEN": HUB_TOKEN,
               "HF_HOME": str(tmp_path / "hf"), "NO_PROXY": "127.0.0.1,localhost", "no_proxy": "127.0.0.1,localhost",
               "HF_HUB_DISABLE_PROGRESS_BARS": "1", "OMP_NUM_THREADS": "1"}
        r = subprocess.run([sys.executable, "-c", DRIVER, json.dumps({"run": str(run)})], env=env, capture_output=True,
                           text=True, timeout=240, cwd=tmp_path)
        files = {p: hub.files(f"val-test/tiny-{p}", repo_type="model") for p in ("represent", "offline")} if r.returncode == 0 else {}
    finally:
        hub.stop()
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    assert "ACTION torch.Size([1, 4])" in r.stdout
    assert "-> val-test/tiny-offline" in r.stdout and "tiny-afford" not in r.stdout
    card = files["offline"]["README.md"].decode()
    assert card.startswith("---\n") and "license: cc-by-4.0" in card and "library_name: lerobot" in card
    assert "lerobot-eval --policy.path=val-test/tiny-offline --env.type=val_sawyer" in card
    assert "final loss_q: 0.25" in card and "recipe `smoke` (seed 4)" in card
    assert {"vqvae/model.safetensors", "policy_preprocessor.json", "config.json"} <= set(files["offline"])
    assert "val_vqvae" in files["represent"]["README.md"].decode()


def test_push_refusals_name_what_is_wrong(tmp_path, capsys):
    from val_lerobot.cli.train import main

    assert main(["push", f"run_dir={tmp_path}", "repo_id=val-test/x"]) == 2
    assert "holds no config.yaml" in capsys.readouterr().err
    run = _tiny_run(tmp_path / "run")
    assert main(["push", f"run_dir={run}", "repo_id=no-namespace"]) == 2
    assert "expected a Hub repo id 'namespace/name'" in capsys.readouterr().err
    assert main(["push", f"run_dir={run}", "repo_id=a/b", "phases=[collect]"]) == 2
    assert "expected some of represent, afford, offline, online" in capsys.readouterr().err
