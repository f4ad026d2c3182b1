"""Latent cache: aligned with frames, equal to direct encoding, stale/foreign caches detected."""

from __future__ import annotations

import pytest
import torch

from val_lerobot.constants import LATENT_CODES_0, LATENT_CODES_T, OBS_IMAGE
from val_lerobot.datasets.latent_cache import (
    build_latent_cache,
    cache_dir_for,
    cached_z,
    cache_path_for,
    load_latent_cache,
)
from val_lerobot.datasets.open import open_dataset
from val_lerobot.errors import UserError
from val_lerobot.policies.vqvae.configuration_vqvae import VQVAEConfig
from val_lerobot.policies.vqvae.modeling_vqvae import VQVAEPolicy
from val_lerobot.testing.model_fixtures import write_tiny_dataset

SMALL = dict(first_channels=16, hidden_channels=32, residual_channels=16)


def _vqvae(seed: int = 0, **kw) -> VQVAEPolicy:
    torch.manual_seed(seed)
    return VQVAEPolicy(VQVAEConfig(device="cpu", **{**SMALL, **kw})).eval()


@pytest.fixture
def dataset(tmp_path):
    return write_tiny_dataset(tmp_path / "tiny", episodes=3, frames=4)


def test_cache_matches_direct_encoding_and_is_frame_aligned(dataset):
    vq = _vqvae()
    cache = build_latent_cache(dataset, vq, batch_size=5)
    assert cache.path == cache_path_for(dataset, vq.encoder_hash()) and cache.path.is_file()
    assert cache.path.parent == cache_dir_for(dataset) and cache.path.parent.parent == dataset.parent
    ds = open_dataset(dataset)
    assert len(cache) == len(ds) == 12
    frames = torch.stack([ds[i][OBS_IMAGE] for i in range(len(ds))])
    assert torch.equal(cache.codes, vq.encode_indices(frames))
    assert torch.equal(cache.z(), vq.encode(frames))
    assert cache.episode_index.tolist() == [e for e in range(3) for _ in range(4)]
    assert cache.frame_index.tolist() == list(range(4)) * 3
    # PixelCNN pairs: each target with its episode's first frame
    pairs = cache.pixelcnn_pairs(torch.tensor([0, 5, 11]))
    assert torch.equal(pairs[LATENT_CODES_0], cache.codes[[0, 4, 8]])
    assert torch.equal(pairs[LATENT_CODES_T], cache.codes[[0, 5, 11]])
    # reload is identical; building again re-encodes nothing
    again = load_latent_cache(dataset, vq)
    assert torch.equal(again.codes, cache.codes) and again.encoder_hash == vq.encoder_hash()
    mtime = cache.path.stat().st_mtime_ns
    build_latent_cache(dataset, vq)
    assert cache.path.stat().st_mtime_ns == mtime
    assert not list(cache.path.parent.glob(".tmp-*"))


def test_a_cache_from_another_encoder_is_detected(dataset):
    build_latent_cache(dataset, _vqvae(seed=0))
    other = _vqvae(seed=1)
    with pytest.raises(UserError, match="no latent cache for encoder .* built by other encoders"):
        load_latent_cache(dataset, other)
    # a file whose recorded hash disagrees (copied/renamed by hand) is refused too
    src = cache_path_for(dataset, _vqvae(seed=0).encoder_hash())
    src.rename(cache_path_for(dataset, other.encoder_hash()))
    with pytest.raises(UserError, match="was built by encoder"):
        load_latent_cache(dataset, other)


def test_frames_appended_later_make_the_cache_stale_then_are_encoded(dataset, tmp_path):
    vq = _vqvae()
    build_latent_cache(dataset, vq)
    # a longer dataset at the same place: the old cache covers a prefix
    bigger = write_tiny_dataset(tmp_path / "bigger", episodes=4, frames=4)
    cache_dir_for(bigger).mkdir()
    cache_path_for(dataset, vq.encoder_hash()).rename(cache_path_for(bigger, vq.encoder_hash()))
    with pytest.raises(UserError, match="covers 12 frames but dataset .* has 16"):
        load_latent_cache(bigger, vq)
    cache = build_latent_cache(bigger, vq)
    assert len(cache) == 16 and cache.episode_index[-1] == 3
    ds = open_dataset(bigger)
    assert torch.equal(cache.codes[12:], vq.encode_indices(torch.stack([ds[i][OBS_IMAGE] for i in range(12, 16)])))


def test_missing_camera_key_and_corrupt_file_are_clear(dataset):
    with pytest.raises(UserError, match="has no camera key 'observation.images.wrist'"):
        build_latent_cache(dataset, _vqvae(image_key="observation.images.wrist"))
    vq = _vqvae()
    path = cache_path_for(dataset, vq.encoder_hash())
    path.parent.mkdir(parents=True)
    path.write_bytes(b"not a safetensors file")
    with pytest.raises(UserError, match="cannot be read"):
        load_latent_cache(dataset, vq)
    assert len(build_latent_cache(dataset, vq)) == 12  # a damaged cache is rebuilt


def test_float_latents_are_built_once_per_name_and_rebuilt_when_stale_or_damaged(tmp_path, caplog):
    """cached_z (CCRIG's CVAE latents of a prior): computed once, then read; a file of another row count or
    a damaged one is computed again, never used."""
    root = tmp_path / "prior"
    calls = []

    def build(rows):
        def make():
            calls.append(rows)
            return torch.arange(rows * 3, dtype=torch.float32).view(rows, 3)
        return make

    z = cached_z(root, "cvae-z-abc", 5, build(5))
    path = cache_dir_for(root) / "cvae-z-abc.safetensors"
    assert path.is_file() and calls == [5] and z.shape == (5, 3)
    again = cached_z(root, "cvae-z-abc", 5, build(5))
    assert calls == [5] and torch.equal(again, z)  # read, not built
    assert not list(cache_dir_for(root).glob(".tmp-*"))  # written atomically, nothing left behind
    grown = cached_z(root, "cvae-z-abc", 7, build(7))  # frames appended to the prior since
    assert calls == [5, 7] and grown.shape == (7, 3)
    cached_z(root, "cvae-z-other", 7, build(7))  # another encoder: its own file
    assert calls == [5, 7, 7] and len(list(cache_dir_for(root).glob("cvae-z-*.safetensors"))) == 2
    path.write_bytes(b"not a safetensors file")
    with caplog.at_level("WARNING"):
        fixed = cached_z(root, "cvae-z-abc", 7, build(7))
    assert calls == [5, 7, 7, 7] and torch.equal(fixed, grown) and "unreadable" in caplog.text


def test_frames_in_memory_give_the_same_cache_and_extend_a_prefix(dataset, tmp_path):
    """The recipes hand the prior's in-memory frames to the cache builder: the same codes, rows and
    file as encoding through LeRobotDataset, and a cache of a prefix is extended, not rebuilt."""
    from val_lerobot.datasets.frames import load_frames

    vq = _vqvae()
    via_dataset = build_latent_cache(dataset, vq, batch_size=5)
    cache_path_for(dataset, vq.encoder_hash()).unlink()
    frames = load_frames(dataset)
    in_memory = build_latent_cache(dataset, vq, batch_size=5, frames=frames)
    assert torch.equal(in_memory.codes, via_dataset.codes)
    assert torch.equal(in_memory.episode_index, via_dataset.episode_index)
    assert torch.equal(in_memory.frame_index, via_dataset.frame_index)
    assert torch.equal(load_latent_cache(dataset, vq).codes, via_dataset.codes)
    bigger = write_tiny_dataset(tmp_path / "bigger", episodes=4, frames=4)
    cache_dir_for(bigger).mkdir()
    cache_path_for(dataset, vq.encoder_hash()).rename(cache_path_for(bigger, vq.encoder_hash()))
    grown = build_latent_cache(bigger, vq, frames=load_frames(bigger))
    assert len(grown) == 16 and grown.episode_index[12:].tolist() == [3] * 4
    ds = open_dataset(bigger)
    assert torch.equal(grown.codes[12:], vq.encode_indices(torch.stack([ds[i][OBS_IMAGE] for i in range(12, 16)])))
    with pytest.raises(UserError, match="this encoder reads 'observation.images.wrist'"):
        build_latent_cache(dataset, _vqvae(image_key="observation.images.wrist"), frames=frames)
