"""afford.val_episodes: the PixelCNN trains on all but the last episodes and reports its NLL on them."""

import json

import numpy as np
import pytest
import torch

from val_lerobot.constants import LATENT_CODES_0, LATENT_CODES_T
from val_lerobot.datasets.latent_cache import LatentCache
from val_lerobot.errors import ArgsError, UserError
from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy
from val_lerobot.recipes import config as C
from val_lerobot.recipes.fit import fit
from val_lerobot.recipes.phases import afford as A
from val_lerobot.recipes.phases.represent import _image_batches


def cache(lengths):
    """A latent cache whose frame i has code i at every position, so codes name their rows."""
    episode = torch.cat([torch.full((n,), e) for e, n in enumerate(lengths)])
    frame = torch.cat([torch.arange(n) for n in lengths])
    codes = torch.arange(len(episode)).view(-1, 1, 1).expand(-1, 2, 2)
    return LatentCache(codes=codes, episode_index=episode, frame_index=frame, codebook=torch.randn(len(episode), 3),
                       encoder_hash="h", image_key="observation.image")


def test_the_last_episodes_validate_and_never_train():
    latents = cache([5, 3, 4, 6, 2])
    train, val = A.split_episodes(latents, 2, seed=0)
    assert set(latents.episode_index[train].tolist()) == {0, 1, 2} and len(train) == 12
    assert sorted(val.tolist()) == list(range(12, 20))  # every frame of episodes 3 and 4 (fewer than VAL_PAIRS)
    # Training pairs are drawn from the training rows only, each with its own episode's first frame.
    batch = A._code_pair_batches(latents, train, 256)(torch.Generator().manual_seed(1))
    rows_t, rows_0 = batch[LATENT_CODES_T][:, 0, 0], batch[LATENT_CODES_0][:, 0, 0]
    assert set(rows_t.tolist()) == set(range(12))  # 256 draws reach every training frame, and no other
    assert torch.equal(rows_0, latents.first_frame_rows()[rows_t])


def test_no_held_out_episodes_draws_exactly_the_old_batches():
    latents = cache([5, 3, 4])
    train, val = A.split_episodes(latents, 0, seed=0)
    assert len(val) == 0 and torch.equal(train, torch.arange(12))
    new = A._code_pair_batches(latents, train, 16)(torch.Generator().manual_seed(7))
    old = latents.pixelcnn_pairs(torch.randint(12, (16,), generator=torch.Generator().manual_seed(7)))
    assert new.keys() == old.keys() and all(torch.equal(new[k], old[k]) for k in new)


def test_validation_frames_are_capped_and_drawn_the_same_way_twice(monkeypatch):
    monkeypatch.setattr(A, "VAL_PAIRS", 3)
    latents = cache([5, 3, 4, 6])
    _, val = A.split_episodes(latents, 2, seed=4)
    assert len(val) == 3 and set(latents.episode_index[val].tolist()) <= {2, 3}
    assert torch.equal(val, A.split_episodes(latents, 2, seed=4)[1])


def test_holding_out_every_episode_or_a_negative_count_is_refused():
    with pytest.raises(UserError, match="holds out every episode of the prior data"):
        A.split_episodes(cache([2, 2]), 2, seed=0)
    with pytest.raises(ArgsError, match="afford.val_episodes must be >= 0"):
        C.AffordConfig(val_episodes=-1)


IMAGES = np.random.default_rng(0).integers(0, 256, (40, 16, 16, 3), dtype=np.uint8)


def tiny_vqvae():
    torch.manual_seed(0)
    return VQVAEPolicy(VQVAEConfig(device="cpu", image_size=16, num_embeddings=16, first_channels=8, hidden_channels=8,
                                   residual_channels=4, num_residual_layers=1))


def test_validation_is_logged_at_checkpoints_and_leaves_training_unchanged(tmp_path):
    drawn = {"with": [], "without": []}

    def sampler(key):
        inner = _image_batches(IMAGES, 4)

        def sample(gen):
            drawn[key].append(float(torch.rand(1)))  # what the global RNG gives training at each step
            return inner(gen)

        return sample

    calls = []

    def validate():
        calls.append(torch.is_grad_enabled())
        torch.rand(100)  # draws from the global RNG, which fit() must restore
        return {"val_thing": 0.5}

    def run(key, **kw):
        policy = tiny_vqvae()
        last = fit(policy, sampler(key), steps=5, lr=1e-3, out_dir=tmp_path / key, seed=3, checkpoint_every=2,
                   log_every=1, progress=False, **kw)
        assert policy.training
        return {k: v.clone() for k, v in policy.state_dict().items()}, last

    ref, last_ref = run("without")
    got, last = run("with", validate=validate)
    assert calls == [False, False, False]  # steps 2, 4 and the last, 5; without gradients
    assert drawn["with"] == drawn["without"]
    assert all(torch.equal(ref[k], got[k]) for k in ref)
    assert last["val_thing"] == 0.5 and "val_thing" not in last_ref
    rows = [json.loads(line) for line in (tmp_path / "with" / "metrics.jsonl").read_text().splitlines()]
    assert [r["step"] for r in rows if "val_thing" in r] == [2, 4, 5]
