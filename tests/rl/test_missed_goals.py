"""online.missed_goals: how a practice episode that never came within eps of its goal is stored."""

from __future__ import annotations

import pytest
import torch

from val_lerobot.constants import GOAL_LATENT
from val_lerobot.rl import LatentReplayBuffer
from val_lerobot.rl.online import store_episode
from val_lerobot.rl.relabel import RelabelConfig, TransitionSampler

EPS = 1.0


def episode(end: float) -> torch.Tensor:
    """Four 2-d latents walking along x from 0 to `end`."""
    return torch.stack([torch.linspace(0, end, 4), torch.zeros(4)], dim=1)


GOAL = torch.tensor([3.0, 0.0])


@pytest.mark.parametrize("mode", ["keep", "hindsight", "drop"])
def test_a_reached_goal_is_kept_in_every_mode(mode):
    buf = LatentReplayBuffer(64, 2, 4)
    # the second frame (x = 2.2) is 0.8 from the goal: within eps, though the episode walks past it
    z = torch.tensor([[0.0, 0.0], [2.2, 0.0], [5.0, 0.0], [7.0, 0.0]])
    assert store_episode(buf, z, torch.zeros(4, 4), GOAL, EPS, mode)
    assert buf.next_episode_id == 1
    has_goal, rows = buf.kept_goals(torch.tensor([0]))
    assert has_goal.item() and torch.equal(buf.goals[rows[0]], GOAL)


def test_the_first_frame_does_not_count_as_reaching():
    buf = LatentReplayBuffer(64, 2, 4)
    z = torch.tensor([[3.0, 0.0], [9.0, 0.0], [9.0, 0.0], [9.0, 0.0]])  # starts on the goal, then leaves
    assert not store_episode(buf, z, torch.zeros(4, 4), GOAL, EPS, "hindsight")


def test_missed_goal_modes():
    z, a = episode(1.5), torch.zeros(4, 4)  # ends 1.5 from the goal: missed
    kept = LatentReplayBuffer(64, 2, 4)
    assert not store_episode(kept, z, a, GOAL, EPS, "keep")
    assert kept.kept_goals(torch.tensor([0]))[0].item()

    hindsight = LatentReplayBuffer(64, 2, 4)
    assert not store_episode(hindsight, z, a, GOAL, EPS, "hindsight")
    assert hindsight.next_episode_id == 1 and hindsight.num_transitions == 3
    assert hindsight.goals is None or not hindsight.kept_goals(torch.tensor([0]))[0].item()
    # its "keep" rows fall back to hindsight: every goal is a later frame of the episode, never GOAL
    sampler = TransitionSampler(hindsight, 256, RelabelConfig(keep=1.0, future=0.0, affordance=0.0),
                                generator=torch.Generator().manual_seed(0))
    goals = sampler.sample()[GOAL_LATENT]
    assert not (goals == GOAL).all(dim=1).any()
    assert set(goals[:, 0].tolist()) <= set(z[1:, 0].tolist())

    dropped = LatentReplayBuffer(64, 2, 4)
    assert not store_episode(dropped, z, a, GOAL, EPS, "drop")
    assert dropped.next_episode_id == 0 and len(dropped) == 0
