"""CC-VAE (CCRIG baseline): goal sampling given x_0, the ELBO terms, clear errors."""

from __future__ import annotations

import pytest
import torch

from val_lerobot.constants import OBS_IMAGE
from val_lerobot.errors import UserError
from val_lerobot.testing.model_fixtures import blob_images
from val_lerobot.policies.ccvae.configuration_ccvae import CCVAEConfig
from val_lerobot.policies.ccvae.modeling_ccvae import CCVAEPolicy



def _policy(**kw) -> CCVAEPolicy:
    torch.manual_seed(0)
    return CCVAEPolicy(CCVAEConfig(device="cpu", **kw))


def test_sample_goals_shapes_and_seed():
    p = _policy().eval()
    x0 = torch.rand(3, 3, 48, 48, generator=torch.Generator().manual_seed(0))
    a = p.sample_goals(x0, num_samples=4, seed=5)
    b = p.sample_goals(x0, num_samples=4, seed=5)
    c = p.sample_goals(x0, num_samples=4, seed=6)
    assert a["z"].shape == (12, p.config.goal_dim) and a["images"].shape == (12, 3, 48, 48)
    assert torch.equal(a["z"], b["z"]) and not torch.equal(a["z"], c["z"])
    assert float(a["images"].min()) >= 0 and float(a["images"].max()) <= 1
    # the context part of every goal of one image is that image's context
    ctx = p.context(x0)
    assert torch.allclose(a["z"][:4, p.config.latent_dim :], ctx[0].expand(4, -1))
    # encode gives (mu, c) of the same size as sampled goals
    assert p.encode(x0, x0).shape == (3, p.config.goal_dim)


def test_training_lowers_the_loss():
    p = _policy(channels=(8, 16, 32))
    x = blob_images(8, seed=1).view(4, 2, 3, 48, 48)
    opt = p.config.get_optimizer_preset().build(p.parameters())
    losses = []
    for _ in range(25):
        loss, info = p.forward({OBS_IMAGE: x})
        losses.append(loss.item())
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert losses[-1] < 0.7 * losses[0]
    assert info["kld"] >= 0


def test_bad_inputs_get_clear_errors():
    p = _policy(channels=(8, 16, 32))
    with pytest.raises(UserError, match=r"expects \(x_0, x_t\) pairs"):
        p.forward({OBS_IMAGE: torch.rand(2, 3, 48, 48)})
    with pytest.raises(UserError, match=r"built for \(3, 48, 48\)"):
        p.forward({OBS_IMAGE: torch.rand(2, 2, 3, 64, 64)})
    with pytest.raises(UserError, match="no camera key"):
        p.forward({"observation.images.top": torch.rand(2, 2, 3, 48, 48)})
