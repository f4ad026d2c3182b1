"""GoalPool serves each z_0 the goals presampled for its own initial frame, also across joined pools."""

import torch

from val_lerobot.rl.goal_pool import GoalPool


def _pool(initial: list[float], goals_per: int, base: float) -> GoalPool:
    """1-d latents: initial frame i at initial[i], its goals base + 10 i + 0..goals_per-1."""
    init = torch.tensor(initial).reshape(-1, 1)
    goals = base + 10 * torch.arange(len(initial)).reshape(-1, 1, 1) + torch.arange(goals_per).reshape(1, -1, 1)
    return GoalPool(init, goals.float(), torch.Generator().manual_seed(0))


def test_each_z0_gets_a_goal_of_its_nearest_initial_frame_uniformly():
    pool = _pool([0.0, 5.0], goals_per=4, base=100.0)
    z0 = torch.tensor([[0.2]] * 2000 + [[4.9]] * 2000)
    g = pool(z0).squeeze(1)
    assert set(g[:2000].tolist()) == {100.0, 101.0, 102.0, 103.0}  # frame 0's goals only
    assert set(g[2000:].tolist()) == {110.0, 111.0, 112.0, 113.0}  # frame 1's goals only
    counts = torch.bincount((g[:2000] - 100).long(), minlength=4).float()
    assert (counts / 2000 - 0.25).abs().max() < 0.05  # uniform over its 4 goals


def test_a_union_of_pools_with_different_goal_counts_keeps_each_frames_goals():
    prior = _pool([0.0, 5.0, 9.0], goals_per=2, base=100.0)  # few goals per prior episode
    scene = _pool([50.0], goals_per=16, base=500.0)  # many for the practised scene
    pool = GoalPool.union([prior, scene], torch.Generator().manual_seed(1))
    assert len(pool) == 4
    g = pool(torch.tensor([[9.1]] * 500 + [[49.0]] * 3000)).squeeze(1)
    assert set(g[:500].tolist()) == {120.0, 121.0}
    assert set(g[500:].tolist()) == {500.0 + k for k in range(16)}  # all 16, none of the prior ones
    counts = torch.bincount((g[500:] - 500).long(), minlength=16).float()
    assert (counts / 3000 - 1 / 16).abs().max() < 0.025
