"""The latent replay buffer: contiguous episodes, valid transitions and futures, FIFO eviction."""

from __future__ import annotations

import pytest
import torch

from val_lerobot.errors import UserError
from val_lerobot.rl import LatentReplayBuffer


def test_from_arrays_groups_episodes_and_counts(tagged):
    # frames of episode 1 come first in the cache: grouping is by episode index, stable in time
    z = torch.cat([tagged.episode(1, 3), tagged.episode(0, 4)])
    ep = torch.tensor([1, 1, 1, 0, 0, 0, 0])
    buf = LatentReplayBuffer.from_arrays(z, ep, torch.zeros(7, 2))
    assert (len(buf), buf.num_transitions) == (7, 5)
    assert buf.z[:4, 0].tolist() == [0, 0, 0, 0] and buf.z[:4, 1].tolist() == [0, 1, 2, 3]
    assert buf.steps_left.tolist() == [3, 2, 1, 0, 2, 1, 0]


def test_transitions_never_cross_episodes_and_futures_stay_in_the_episode(tagged):
    buf = tagged.buffer([5, 2, 9, 3, 7])
    g = torch.Generator().manual_seed(0)
    idx = buf.sample_transitions(4000, g)
    z, z_next = buf.z[idx], buf.z[buf.next_slots(idx)]
    assert torch.equal(z[:, 0], z_next[:, 0]) and torch.equal(z_next[:, 1], z[:, 1] + 1)
    fut = buf.z[buf.future_slots(idx, g)]
    assert torch.equal(fut[:, 0], z[:, 0])  # same episode
    assert (fut[:, 1] >= z[:, 1] + 1).all()  # t' >= t + 1 (the next frame is a possible goal)
    lengths = torch.tensor([5, 2, 9, 3, 7])
    assert (fut[:, 1] <= lengths[z[:, 0].long()] - 1).all()
    # every future step t+1 .. T-1 is drawn: from frame 0 of episode 2 (9 frames) all of 1..8
    first = idx[(z[:, 0] == 2) & (z[:, 1] == 0)]
    steps = buf.z[buf.future_slots(first.repeat(200), g), 1]
    assert set(steps.long().tolist()) == set(range(1, 9))
    assert torch.equal(buf.z[buf.first_slots(idx), 1], torch.zeros(len(idx)))


def test_uniform_over_transitions(tagged):
    buf = tagged.buffer([2, 11])  # 1 + 10 transitions
    idx = buf.sample_transitions(22_000, torch.Generator().manual_seed(1))
    share_first = float((buf.z[idx, 0] == 0).float().mean())
    assert share_first == pytest.approx(1 / 11, abs=0.01)


def test_fifo_evicts_whole_oldest_episodes(tagged):
    buf = LatentReplayBuffer(capacity=10, latent_dim=4, action_dim=2)
    for e, n in enumerate([4, 4, 4]):  # the third wraps around and overwrites episode 0's frames
        buf.add_episode(tagged.episode(e, n), torch.zeros(n, 2))
    assert len(buf) == 8 and buf.num_transitions == 6
    stored = set(buf.z[buf.episode >= 0, 0].long().tolist())
    assert stored == {1, 2}  # episode 0 evicted whole, 2 of its 4 slots merely freed
    buf.add_episode(tagged.episode(3, 5), torch.zeros(5, 2))  # slots 2..6: the 2 free ones, then episode 1
    assert set(buf.z[buf.episode >= 0, 0].long().tolist()) == {2, 3}
    assert len(buf) == 9 and buf.num_transitions == 7
    idx = buf.sample_transitions(500, torch.Generator().manual_seed(0))
    assert set(buf.z[idx, 0].long().tolist()) == {2, 3}
    assert (buf.z[buf.next_slots(idx), 1] == buf.z[idx, 1] + 1).all()  # also across the wrap (9 -> 0)
    assert (buf.z[buf.next_slots(idx), 0] == buf.z[idx, 0]).all()
    fut = buf.z[buf.future_slots(idx), :2]
    assert (fut[:, 0] == buf.z[idx, 0]).all() and (fut[:, 1] > buf.z[idx, 1]).all()


def test_from_arrays_over_capacity_keeps_the_newest_episodes(tagged):
    buf = tagged.buffer([4, 4, 4], capacity=9)
    assert set(buf.z[buf.episode >= 0, 0].long().tolist()) == {1, 2} and len(buf) == 8


def test_bad_inputs_are_named(tagged):
    with pytest.raises(UserError, match="single frame"):
        tagged.buffer([3, 1])
    buf = LatentReplayBuffer(capacity=10, latent_dim=4, action_dim=2)
    with pytest.raises(UserError, match="no transitions"):
        buf.sample_transitions(1)
    with pytest.raises(UserError, match="'z' has shape"):
        buf.add_episode(torch.zeros(3, 5), torch.zeros(3, 2))
    with pytest.raises(UserError, match="NaN"):
        buf.add_episode(torch.full((3, 4), float("nan")), torch.zeros(3, 2))
    with pytest.raises(UserError, match="one action per frame"):
        buf.add_episode(torch.zeros(3, 4), torch.zeros(2, 2))
    with pytest.raises(UserError, match="capacity"):
        buf.add_episode(torch.zeros(11, 4), torch.zeros(11, 2))


def test_save_load_round_trip_continues_identically(tagged, tmp_path):
    buf = LatentReplayBuffer(capacity=30, latent_dim=4, action_dim=2, max_episodes=4)
    for e in range(6):  # wraps around: eviction state, pointer and goals must all survive
        buf.add_episode(tagged.episode(e, 4 + e), torch.full((4 + e, 2), float(e)), goal=torch.full((4,), -e - 1.0))
    buf.save(tmp_path / "replay.safetensors")
    loaded = LatentReplayBuffer.load(tmp_path / "replay.safetensors")
    for b in (buf, loaded):
        b.add_episode(tagged.episode(9, 5), torch.zeros(5, 2))
    for name in ("z", "action", "episode", "steps_left", "goal_owner", "goals"):
        assert torch.equal(getattr(buf, name), getattr(loaded, name)), name
    assert (buf.ptr, buf.num_frames, buf.num_transitions) == (loaded.ptr, loaded.num_frames, loaded.num_transitions)
    g1, g2 = torch.Generator().manual_seed(0), torch.Generator().manual_seed(0)
    assert torch.equal(buf.sample_transitions(100, g1), loaded.sample_transitions(100, g2))
    (tmp_path / "bad.safetensors").write_bytes(b"not a buffer")
    with pytest.raises(UserError, match="cannot read replay buffer"):
        LatentReplayBuffer.load(tmp_path / "bad.safetensors")
