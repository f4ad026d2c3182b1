"""The training loop resumes exactly: a run interrupted after any step ends with the same weights."""

import numpy as np
import pytest
import torch

from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy
from val_lerobot.recipes.checkpoint import find_checkpoint
from val_lerobot.recipes.fit import fit
from val_lerobot.recipes.phases.represent import _image_batches


def tiny_vqvae():
    torch.manual_seed(0)
    cfg = VQVAEConfig(device="cpu", image_size=16, num_embeddings=16, first_channels=8, hidden_channels=8,
                      residual_channels=4, num_residual_layers=1)
    return VQVAEPolicy(cfg)


IMAGES = np.random.default_rng(0).integers(0, 256, (40, 16, 16, 3), dtype=np.uint8)


class Interrupt(Exception):
    pass


def interrupting(sample, after: int):
    calls = {"n": 0}

    def wrapped(gen):
        if calls["n"] == after:
            raise Interrupt
        calls["n"] += 1
        return sample(gen)

    return wrapped


def weights(policy):
    return {k: v.clone() for k, v in policy.state_dict().items()}


def run(out, sample, steps=6):
    policy = tiny_vqvae()
    fit(policy, sample, steps=steps, lr=1e-3, out_dir=out, seed=3, checkpoint_every=2, log_every=1, progress=False)
    return weights(policy)


@pytest.mark.parametrize("stop_after", [1, 3])
def test_interrupted_run_ends_with_identical_weights(tmp_path, stop_after):
    reference = run(tmp_path / "a", _image_batches(IMAGES, 4))
    with pytest.raises(Interrupt):
        run(tmp_path / "b", interrupting(_image_batches(IMAGES, 4), stop_after))
    resumed = run(tmp_path / "b", _image_batches(IMAGES, 4))
    assert reference.keys() == resumed.keys()
    for k in reference:
        torch.testing.assert_close(resumed[k], reference[k], rtol=0, atol=0, msg=k)


def test_training_changes_weights_and_logs(tmp_path):
    before = weights(tiny_vqvae())
    after = run(tmp_path / "c", _image_batches(IMAGES, 4), steps=2)
    assert any(not torch.equal(before[k], after[k]) for k in before)
    lines = (tmp_path / "c" / "metrics.jsonl").read_text().splitlines()
    assert len(lines) == 2 and '"recon_loss"' in lines[0]
    assert find_checkpoint(tmp_path / "c" / "checkpoint") is not None
