"""val-train checks every input before it writes its run folder or trains: damaged or hostile datasets
and broken models give one line naming the file, exit 2, and no run folder is left behind."""

from __future__ import annotations

import json
import shutil

import pytest

from val_lerobot.cli.train import main as train_main


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    """A small VQ-VAE and AWAC policy saved with save_pretrained."""
    from val_lerobot.policies.awac.configuration_awac import AWACConfig
    from val_lerobot.policies.awac.modeling_awac import AWACPolicy
    from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
    from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy

    base = tmp_path_factory.mktemp("models")
    VQVAEPolicy(VQVAEConfig(device="cpu", first_channels=8, hidden_channels=16)).save_pretrained(base / "vqvae")
    AWACPolicy(AWACConfig(device="cpu", policy_hidden=[16], q_hidden=[16])).save_pretrained(base / "awac")
    return base


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    from val_lerobot.options import parse_args
    from val_lerobot.datasets.collect import CollectConfig, collect

    root = tmp_path_factory.mktemp("prior") / "prior"
    collect(parse_args(CollectConfig, ["num_episodes=2", "max_steps=10", "workers=1", f"root={root}",
                                       "repo_id=local/prior"]), progress=False)
    return root


def _refused(tmp_path, capsys, *args):
    run_dir = tmp_path / "run"
    code = train_main(["recipe=smoke", "threads=1", f"run_dir={run_dir}", *args])
    err = capsys.readouterr().err
    lines = [ln for ln in err.strip().splitlines() if ln.startswith("val-train: error:")]
    assert code == 2, err[-3000:]
    assert len(lines) == 1 and "Traceback" not in err, err[-3000:]
    assert not run_dir.exists(), "the run folder was written before the inputs were checked"
    return lines[0]


def test_a_truncated_model_safetensors_is_one_line(models, tmp_path, capsys):
    vq = tmp_path / "vqvae"
    shutil.copytree(models / "vqvae", vq)
    weights = vq / "model.safetensors"
    weights.write_bytes(weights.read_bytes()[:1000])
    line = _refused(tmp_path, capsys, f"represent.path={vq}")
    assert "represent.path=" in line and "model.safetensors is not a readable safetensors file" in line


def test_a_config_that_does_not_match_its_tensors_is_one_line(models, tmp_path, capsys):
    awac = tmp_path / "awac"
    shutil.copytree(models / "awac", awac)
    cfg = json.loads((awac / "config.json").read_text())
    cfg["latent_dim"] = 512
    (awac / "config.json").write_text(json.dumps(cfg))
    line = _refused(tmp_path, capsys, f"offline.path={awac}", "skip=online,evaluate")
    assert "offline.path=" in line and "config.json does not match the tensors in" in line


def test_a_damaged_prior_dataset_is_refused_before_any_phase_trains(dataset, tmp_path, capsys):
    root = tmp_path / "prior"
    shutil.copytree(dataset, root)
    data = root / "data" / "chunk-000" / "file-000.parquet"
    data.write_bytes(data.read_bytes()[:500])
    line = _refused(tmp_path, capsys, f"data.root={root}")
    assert "data.root=" in line and "file-000.parquet is not a readable parquet file" in line


def test_a_prior_dataset_whose_data_path_leads_outside_is_refused(dataset, tmp_path, capsys):
    root = tmp_path / "prior"
    shutil.copytree(dataset, root)
    info = json.loads((root / "meta" / "info.json").read_text())
    info["data_path"] = str(tmp_path / "outside" / "file-{file_index:03d}.parquet")
    (root / "meta" / "info.json").write_text(json.dumps(info))
    line = _refused(tmp_path, capsys, f"data.root={root}")
    assert "outside the dataset folder" in line


def test_a_data_root_without_a_dataset_is_refused_first(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    line = _refused(tmp_path, capsys, f"data.root={tmp_path / 'empty'}")
    assert "holds no LeRobot dataset" in line
