"""Fixtures for the RL tests: one intra-op thread, and buffers whose latents say where they came from."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
import torch

from val_lerobot.rl import LatentReplayBuffer


@pytest.fixture(autouse=True)
def one_thread():
    """One intra-op thread: on the shared 2-core machine small ops run faster and steadier."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


def tagged_episode(episode: int, length: int, dim: int = 4) -> torch.Tensor:
    """Latents (length, dim) that name their frame: z = (episode, step, 0, ...)."""
    z = torch.zeros(length, dim)
    z[:, 0] = episode
    z[:, 1] = torch.arange(length)
    return z


def tagged_buffer(lengths: list[int], capacity: int | None = None, dim: int = 4) -> LatentReplayBuffer:
    """A buffer seeded from arrays, episode e of lengths[e] frames tagged as in `tagged_episode`."""
    z = torch.cat([tagged_episode(e, n, dim) for e, n in enumerate(lengths)])
    ep = torch.cat([torch.full((n,), e) for e, n in enumerate(lengths)])
    actions = torch.zeros(len(ep), 2)
    return LatentReplayBuffer.from_arrays(z, ep, actions, capacity=capacity or len(ep))


@pytest.fixture
def tagged():
    """`tagged.episode(e, n)` and `tagged.buffer(lengths, capacity)` (see the functions above)."""
    return SimpleNamespace(episode=tagged_episode, buffer=tagged_buffer)
