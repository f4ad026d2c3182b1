"""Conditional PixelCNN: causality, incremental == naive sampling, seeded sampling, pair inputs."""

from __future__ import annotations

import pytest
import torch

from val_lerobot.constants import LATENT_CODES_0, LATENT_CODES_T, OBS_IMAGE
from val_lerobot.errors import UserError
from val_lerobot.policies.pixelcnn.configuration_pixelcnn import PixelCNNConfig
from val_lerobot.policies.pixelcnn.gated_pixelcnn import ConditionalGatedPixelCNN
from val_lerobot.policies.pixelcnn.modeling_pixelcnn import PixelCNNPolicy

SMALL = dict(channels=16, num_layers=4, head_channels=32)
"""A narrow PixelCNN with the same structure (mask A 7x7, then mask B 3x3 residual layers)."""


def _net(conditioning: str = "global", grid: int = 12, **kw) -> ConditionalGatedPixelCNN:
    torch.manual_seed(0)
    args = {**SMALL, **kw}
    return ConditionalGatedPixelCNN(num_codes=32, code_dim=5, grid_size=grid, conditioning=conditioning, **args).eval()


@pytest.mark.parametrize("conditioning", ["global", "spatial"])
def test_output_at_a_position_ignores_that_and_later_positions(conditioning):
    net = _net(conditioning, grid=6, num_layers=5)
    G = 6
    g = torch.Generator().manual_seed(0)
    codes = torch.randint(0, 32, (1, G, G), generator=g)
    z0 = torch.randn(1, 5, G, G, generator=g)
    base = net(codes, z0)  # (1, K, G, G)
    for pos in range(G * G):
        i, j = divmod(pos, G)
        perturbed = codes.clone().view(-1)
        perturbed[pos:] = torch.randint(0, 32, (G * G - pos,), generator=g)
        out = net(perturbed.view(1, G, G), z0)
        # positions up to and including pos see only codes before them: unchanged
        flat_base, flat_out = base.flatten(2), out.flatten(2)
        assert torch.allclose(flat_base[..., : pos + 1], flat_out[..., : pos + 1], atol=1e-5), (i, j)
    # and the model is not blind: changing an earlier code changes a later output
    changed = codes.clone()
    changed[0, 0, 0] = (changed[0, 0, 0] + 1) % 32
    assert not torch.allclose(net(changed, z0)[..., 1, 1], base[..., 1, 1])


def test_receptive_field_is_exactly_the_past_at_full_depth():
    """At 15 layers the last position depends on every earlier position (no blind spot) and on
    nothing at or after it: the gradient of its logits w.r.t. the embedded input says which."""
    net = _net(num_layers=15, grid=12)
    codes = torch.randint(0, 32, (1, 12, 12), generator=torch.Generator().manual_seed(1))
    x = net.embedding(codes).permute(0, 3, 1, 2).detach().requires_grad_(True)
    v = h = x
    for layer, c in zip(net.layers, net.conditioning_biases(torch.randn(1, 5, 12, 12))):
        v, h = layer(v, h, c)
    net.head(h)[0, :, 11, 11].sum().backward()
    seen = (x.grad.abs().sum(1)[0] > 0).flatten()
    assert seen[:-1].all() and not seen[-1]


@pytest.mark.parametrize("conditioning", ["global", "spatial"])
def test_incremental_sampling_equals_naive_sampling(conditioning):
    net = _net(conditioning, grid=12, num_layers=6)
    z0 = torch.randn(3, 5, 12, 12, generator=torch.Generator().manual_seed(2))
    codes_n, logits_n = net.sample_naive(z0, temperature=0.8, generator=torch.Generator().manual_seed(7))
    codes_i, logits_i = net.sample(z0, temperature=0.8, generator=torch.Generator().manual_seed(7))
    assert torch.allclose(logits_n, logits_i, atol=1e-4)
    assert torch.equal(codes_n, codes_i)


def test_conditioning_changes_the_distribution():
    net = _net()
    codes = torch.randint(0, 32, (1, 12, 12))
    a = net(codes, torch.zeros(1, 5, 12, 12))
    b = net(codes, torch.ones(1, 5, 12, 12))
    assert not torch.allclose(a, b)


def _policy(**kw) -> PixelCNNPolicy:
    torch.manual_seed(0)
    return PixelCNNPolicy(PixelCNNConfig(device="cpu", **{**SMALL, **kw}))


def test_sample_goals_shapes_determinism_and_temperature():
    p = _policy()
    x0 = torch.rand(4, 3, 48, 48, generator=torch.Generator().manual_seed(0))
    a = p.sample_goals(x0, num_samples=3, seed=11)
    b = p.sample_goals(x0, num_samples=3, seed=11)
    c = p.sample_goals(x0, num_samples=3, seed=12)
    assert a["codes"].shape == (12, 12, 12) and a["codes"].dtype == torch.long
    assert a["z"].shape == (12, 720)
    assert torch.equal(a["codes"], b["codes"]) and not torch.equal(a["codes"], c["codes"])
    assert torch.equal(a["z"], p.vqvae.indices_to_latent(a["codes"]))
    # very low temperature: nearly greedy, so repeated samples agree far more often
    cold = p.sample_goals(x0[:1], num_samples=4, temperature=1e-3, seed=1)["codes"]
    hot = p.sample_goals(x0[:1], num_samples=4, temperature=5.0, seed=1)["codes"]
    agree = lambda c: float((c[0] == c[1:]).float().mean())  # noqa: E731
    assert agree(cold) > agree(hot)
    # codes in, same goals out
    codes_0 = p.vqvae.encode_indices(x0)
    d = p.sample_goals(codes_0=codes_0, num_samples=3, seed=11)
    assert torch.equal(a["codes"], d["codes"])


def test_image_pairs_and_cached_codes_give_the_same_loss():
    p = _policy()
    p.eval()
    pairs = torch.rand(3, 2, 3, 48, 48, generator=torch.Generator().manual_seed(0))
    loss_img, info = p.forward({OBS_IMAGE: pairs})
    codes = p.vqvae.encode_indices(pairs.flatten(0, 1)).view(3, 2, 12, 12)
    loss_codes, _ = p.forward({LATENT_CODES_0: codes[:, 0], LATENT_CODES_T: codes[:, 1]})
    assert torch.allclose(loss_img, loss_codes)
    assert info["nll_bits_per_code"] == pytest.approx(loss_img.item() / 0.6931471805599453)


def test_training_lowers_the_nll_of_a_fixed_pair_set():
    p = _policy()
    g = torch.Generator().manual_seed(0)
    c0 = torch.randint(0, 512, (8, 12, 12), generator=g)
    ct = c0.roll(1, dims=2)  # a simple function of z_0: learnable
    opt = p.config.get_optimizer_preset().build(p.get_optim_params())
    for group in opt.param_groups:
        group["lr"] = 3e-3
    p.train()
    first = None
    for _ in range(40):
        loss, _ = p.forward({LATENT_CODES_0: c0, LATENT_CODES_T: ct})
        first = first or loss.item()
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert loss.item() < 0.7 * first
    assert all(w.grad is None for w in p.vqvae.parameters())  # the VQ-VAE stays frozen


def test_bad_inputs_get_clear_errors():
    p = _policy()
    with pytest.raises(UserError, match=r"expects \(x_0, x_t\) pairs of shape \(B, 2, 3, 48, 48\)"):
        p.forward({OBS_IMAGE: torch.rand(2, 3, 48, 48)})
    with pytest.raises(UserError, match="has 3 frames per sample"):
        p.forward({OBS_IMAGE: torch.rand(2, 3, 3, 48, 48)})
    with pytest.raises(UserError, match=r"built for \(3, 48, 48\)"):
        p.forward({OBS_IMAGE: torch.rand(2, 2, 3, 32, 32)})
    with pytest.raises(UserError, match="no camera key"):
        p.forward({"observation.images.wrist": torch.rand(2, 2, 3, 48, 48)})
    with pytest.raises(UserError, match="outside"):
        p.forward({LATENT_CODES_0: torch.full((1, 12, 12), 512), LATENT_CODES_T: torch.zeros(1, 12, 12)})
    bad = torch.rand(2, 2, 3, 48, 48)
    bad[0, 1, 0, 0, 0] = float("nan")
    with pytest.raises(UserError, match="non-finite"):
        p.forward({OBS_IMAGE: bad})
    with pytest.raises(UserError, match="not a val_vqvae checkpoint"):
        PixelCNNPolicy(PixelCNNConfig(device="cpu", vqvae_path="/nonexistent/vqvae", **SMALL))


def test_pairs_come_from_the_first_frame_of_each_episode(tiny_dataset):
    """The delta-index request LeRobot builds from the config clamps to the episode's first frame."""
    from lerobot.datasets.factory import resolve_delta_timestamps
    from lerobot.datasets.lerobot_dataset import LeRobotDataset, LeRobotDatasetMetadata

    cfg = PixelCNNConfig(device="cpu", **SMALL)
    meta = LeRobotDatasetMetadata("val-test/models", root=tiny_dataset)
    ds = LeRobotDataset("val-test/models", root=tiny_dataset, delta_timestamps=resolve_delta_timestamps(cfg, meta))
    plain = LeRobotDataset("val-test/models", root=tiny_dataset)
    for idx in (0, 3, 6, 11):
        item = ds[idx]
        ep = int(item["episode_index"])
        first = int(meta.episodes[ep]["dataset_from_index"])
        assert item[OBS_IMAGE].shape == (2, 3, 48, 48)
        assert torch.equal(item[OBS_IMAGE][0], plain[first][OBS_IMAGE])
        assert torch.equal(item[OBS_IMAGE][1], plain[idx][OBS_IMAGE])
