"""benchmarks/headline/run.py: where a table's runs look for the prior data and the models."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks" / "headline"))
from run import model_paths  # noqa: E402


def test_a_table_from_nothing_uses_its_own_layout_before_the_vqvae_folder_exists(tmp_path):
    (tmp_path / "val" / "prior").mkdir(parents=True)  # collected; the VQ-VAE job has not started
    prior, vqvae, pixelcnn, cvae = model_paths(tmp_path, trained_here=True)
    assert prior == tmp_path / "val/prior"
    assert vqvae == tmp_path / "vqvae/represent/model" and pixelcnn == tmp_path / "vqvae/afford/model"
    assert cvae == tmp_path / "ccrig/represent/model"


def test_a_reused_folder_is_read_in_the_layout_it_has(tmp_path):
    (tmp_path / "val" / "prior").mkdir(parents=True)
    assert model_paths(tmp_path)[1] == tmp_path / "val/represent/model"  # bench_affordance.py's: val/ trains too
    (tmp_path / "vqvae").mkdir()
    assert model_paths(tmp_path)[1] == tmp_path / "vqvae/represent/model"
