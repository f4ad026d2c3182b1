"""VQ-VAE: straight-through gradient, learning, augmentations, representation API, clear errors."""

from __future__ import annotations

import pytest
import torch

from val_lerobot.constants import OBS_IMAGE
from val_lerobot.errors import UserError
from val_lerobot.testing.model_fixtures import blob_images
from val_lerobot.policies.vqvae.augment import color_jitter, random_resized_crop
from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy, load_vqvae



def _policy(**kw) -> VQVAEPolicy:
    torch.manual_seed(0)
    return VQVAEPolicy(VQVAEConfig(device="cpu", **kw))


SMALL = dict(first_channels=16, hidden_channels=32, residual_channels=16, num_embeddings=64, optimizer_lr=3e-3)
"""A narrow VQ-VAE (same layer structure) so learning tests run in seconds on a shared CPU."""


def test_default_shapes_match_the_paper():
    p = _policy()
    x = blob_images(3)
    assert p.encode_indices(x).shape == (3, 12, 12)
    z = p.encode(x)
    assert z.shape == (3, 720) and p.config.latent_dim == 720
    assert p.decode(z).shape == (3, 3, 48, 48)
    assert p.model.quantizer.codebook.weight.shape == (512, 5)
    # z is the codebook vectors of the indices, channel-first
    idx = p.encode_indices(x)
    grid = p.model.quantizer.codebook.weight[idx]  # (B, 12, 12, 5)
    assert torch.equal(z, grid.permute(0, 3, 1, 2).flatten(1))
    # uint8 HWC frames give the same codes as float CHW ones
    u8 = (x * 255).round().to(torch.uint8)
    assert torch.equal(p.encode_indices(u8.permute(0, 2, 3, 1)), p.encode_indices(u8.float() / 255))


def test_straight_through_gradient_reaches_the_encoder():
    p = _policy()
    x = blob_images(2)
    z_e = p.model.encode_continuous(x)
    z_e.retain_grad()
    z_q, _, _, _ = p.model.quantizer(z_e)
    z_q.retain_grad()
    recon = ((p.model.decode(z_q) - x) ** 2).mean()
    recon.backward()
    # the decoder's gradient at z_q is copied unchanged onto z_e
    assert z_q.grad is not None and float(z_q.grad.abs().sum()) > 0
    assert torch.allclose(z_e.grad, z_q.grad)
    assert all(float(w.grad.abs().sum()) > 0 for w in p.model.encoder.parameters() if w.ndim > 1)
    # the reconstruction term alone gives the codebook no gradient (only the codebook loss does)
    assert p.model.quantizer.codebook.weight.grad is None


def test_quantizer_picks_the_nearest_code():
    p = _policy()
    q = p.model.quantizer
    target = torch.tensor([7, 300, 511])
    z_e = q.codebook.weight[target].detach().view(3, 5, 1, 1) + 1e-5
    assert q.indices(z_e).flatten().tolist() == target.tolist()


def test_tiny_training_run_reduces_reconstruction_error():
    p = _policy(augment=False, **SMALL)
    x = blob_images(8, seed=5)
    opt = p.config.get_optimizer_preset().build(p.parameters())
    p.eval()
    with torch.no_grad():
        initial = float(((p.reconstruct(x) - x) ** 2).mean())
    p.train()
    for _ in range(60):
        loss, info = p.forward({OBS_IMAGE: x})
        opt.zero_grad()
        loss.backward()
        opt.step()
    p.eval()
    with torch.no_grad():
        final = float(((p.reconstruct(x) - x) ** 2).mean())
    assert final < 0.35 * initial, (initial, final)
    assert info["perplexity"] >= 1.0 and 0 <= info["dead_codes"] <= 64


def test_bf16_autocast_learns_as_well(bf16_everywhere):
    x = blob_images(8, seed=5)
    finals = {}
    for bf16 in (False, True):
        p = _policy(augment=False, bf16=bf16, **SMALL)
        opt = p.config.get_optimizer_preset().build(p.parameters())
        for _ in range(30):
            loss, info = p.forward({OBS_IMAGE: x})
            opt.zero_grad()
            loss.backward()
            opt.step()
        finals[bf16] = info["recon_loss"]
    assert finals[True] < 1.5 * finals[False] + 1e-3, finals


def test_codebook_usage_perplexity_and_dead_codes():
    p = _policy()
    idx = torch.zeros(2, 12, 12, dtype=torch.long)
    assert p.codebook_usage(idx) == {"perplexity": pytest.approx(1.0), "dead_codes": 511}
    idx = torch.arange(288).view(2, 12, 12) % 4
    assert p.codebook_usage(idx)["perplexity"] == pytest.approx(4.0, rel=1e-4)
    # running usage: training steps on one image decay unused codes below the threshold
    p.config.usage_decay = 0.5
    for _ in range(20):
        p.forward({OBS_IMAGE: blob_images(1)})
    assert p.dead_codes() >= 400


def test_augmentations_are_batched_in_range_and_seeded():
    x = blob_images(8)
    g = lambda: torch.Generator().manual_seed(3)  # noqa: E731
    y1 = color_jitter(x, (0.75, 1.25), (0.9, 1.1), (0.9, 1.1), (-0.1, 0.1), generator=g())
    y2 = color_jitter(x, (0.75, 1.25), (0.9, 1.1), (0.9, 1.1), (-0.1, 0.1), generator=g())
    assert torch.equal(y1, y2) and y1.shape == x.shape
    assert float(y1.min()) >= 0 and float(y1.max()) <= 1 and not torch.allclose(y1, x)
    # identity factors give the identity
    same = color_jitter(x, (1, 1), (1, 1), (1, 1), (0, 0))
    assert torch.allclose(same, x, atol=1e-5)
    c = random_resized_crop(x, (0.9, 1.0), (0.9, 1.1), generator=g())
    assert c.shape == x.shape and not torch.allclose(c, x)
    assert torch.allclose(random_resized_crop(x, (1, 1), (1, 1)), x, atol=1e-5)
    # per-sample factors: two copies of one image come out different
    pair = color_jitter(x[:1].repeat(2, 1, 1, 1), (0.75, 1.25), (0.9, 1.1), (0.9, 1.1), (-0.1, 0.1), generator=g())
    assert not torch.allclose(pair[0], pair[1])


@pytest.mark.parametrize(
    "batch, message",
    [
        ({OBS_IMAGE: torch.rand(2, 3, 64, 64)}, "built for (3, 48, 48)"),
        ({OBS_IMAGE: torch.rand(2, 1, 48, 48)}, "built for (3, 48, 48)"),
        ({OBS_IMAGE: torch.rand(2, 48, 48)}, "expected (B, 3, 48, 48)"),
        ({"observation.images.wrist": torch.rand(2, 3, 48, 48)}, "no camera key 'observation.images.front'"),
    ],
)
def test_bad_batches_get_clear_errors(batch, message):
    with pytest.raises(UserError, match=message.replace("(", r"\(").replace(")", r"\)")):
        _policy().forward(batch)


def test_nan_in_batch_names_the_key():
    x = blob_images(2)
    x[1, 0, 3, 3] = float("nan")
    with pytest.raises(UserError, match=f"'{OBS_IMAGE}' holds 1 non-finite"):
        _policy().forward({OBS_IMAGE: x})


def test_checkpoint_is_atomic_and_loadable(tmp_path, monkeypatch):
    p = _policy()
    p.save_pretrained(tmp_path / "ok")
    assert sorted(f.name for f in (tmp_path / "ok").iterdir()) == [
        "config.json", "model.safetensors", "policy_postprocessor.json", "policy_preprocessor.json"]
    q = load_vqvae(tmp_path / "ok")
    x = blob_images(2)
    assert torch.equal(p.encode(x), q.encode(x)) and p.encoder_hash() == q.encoder_hash()

    # a failure while writing the weights leaves no checkpoint behind
    import lerobot.policies.pretrained as pretrained

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(pretrained, "save_model_as_safetensor", boom)
    with pytest.raises(OSError, match="disk full"):
        p.save_pretrained(tmp_path / "bad")
    assert list((tmp_path / "bad").iterdir()) == []


def test_load_vqvae_rejects_other_directories(tmp_path):
    with pytest.raises(UserError, match="not a val_vqvae checkpoint"):
        load_vqvae(tmp_path)


def test_encoder_hash_changes_with_the_weights():
    p = _policy()
    h = p.encoder_hash()
    with torch.no_grad():
        p.model.encoder.net[0].weight[0, 0, 0, 0] += 1e-3
    assert p.encoder_hash() != h
