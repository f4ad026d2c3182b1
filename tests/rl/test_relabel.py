"""Goal relabelling: the mix of goal sources holds, rewards are recomputed, batches are well formed."""

from __future__ import annotations

import pytest
import torch

from val_lerobot.constants import ACTION, DONE, GOAL_LATENT, NEXT_OBS_LATENT, OBS_LATENT, REWARD
from val_lerobot.errors import UserError
from val_lerobot.rl import LatentReplayBuffer, RelabelConfig, RewardConfig, TransitionSampler

AFFORDANCE_TAG = -1000.0


def affordance(z0: torch.Tensor) -> torch.Tensor:
    """A stand-in affordance model: marks its samples and echoes the episode of z_0."""
    g = torch.zeros_like(z0)
    g[:, 0] = AFFORDANCE_TAG
    g[:, 1] = z0[:, 0]  # which episode's first frame it was conditioned on
    g[:, 2] = z0[:, 1]  # that frame's step (must be 0)
    return g


def online_buffer(tagged, n_episodes: int = 30) -> LatentReplayBuffer:
    """Episodes with stored goals (-1 - episode, 0, ...), of assorted lengths."""
    buf = LatentReplayBuffer(capacity=2000, latent_dim=4, action_dim=2)
    for e in range(n_episodes):
        n = 3 + (7 * e) % 11
        buf.add_episode(tagged.episode(e, n), torch.zeros(n, 2), goal=torch.tensor([-1.0 - e, 0, 0, 0]))
    return buf


def classify(z: torch.Tensor, goal: torch.Tensor) -> list[str]:
    kinds = []
    for (ep, t), (g0, g1) in zip(z[:, :2].tolist(), goal[:, :2].tolist()):
        if g0 == AFFORDANCE_TAG:
            kinds.append("affordance")
        elif g0 < 0:
            kinds.append("keep" if g0 == -1.0 - ep else "wrong keep")
        elif g0 == ep and g1 > t:
            kinds.append("future")
        else:
            kinds.append("rollout")
    return kinds


@pytest.mark.parametrize("fractions", [
    dict(keep=0.2, future=0.4, affordance=0.4, rollout=0.0),  # the paper's text (default)
    dict(keep=0.3, future=0.6, affordance=0.1, rollout=0.0),  # the authors' code
    dict(keep=0.1, future=0.3, affordance=0.2, rollout=0.4),
])
def test_goal_sources_follow_the_fractions(tagged, fractions):
    buf = online_buffer(tagged)
    sampler = TransitionSampler(buf, 250, RelabelConfig(**fractions), affordance=affordance,
                                generator=torch.Generator().manual_seed(0))
    kinds = []
    for _ in range(20):
        b = sampler.sample()
        kinds += classify(b[OBS_LATENT], b[GOAL_LATENT])
        aff = b[GOAL_LATENT][:, 0] == AFFORDANCE_TAG
        assert torch.equal(b[GOAL_LATENT][aff, 1], b[OBS_LATENT][aff, 0])  # conditioned on its own z_0
        assert (b[GOAL_LATENT][aff, 2] == 0).all()
    n = len(kinds)
    assert "wrong keep" not in kinds
    for kind, frac in fractions.items():
        share = kinds.count(kind) / n
        # rollout goals land in the same episode's future now and then: a little slack for those two
        tol = 0.02 if kind in ("future", "rollout") and fractions["rollout"] else 1e-9
        assert share == pytest.approx(frac, abs=tol), (kind, share)


def test_keep_falls_back_to_future_for_episodes_without_goals(tagged):
    buf = tagged.buffer([6, 9, 4, 12])  # prior data: no goals stored
    sampler = TransitionSampler(buf, 200, RelabelConfig(keep=0.5, future=0.5, affordance=0.0),
                                generator=torch.Generator().manual_seed(0))
    b = sampler.sample()
    assert set(classify(b[OBS_LATENT], b[GOAL_LATENT])) == {"future"}


def test_reward_is_recomputed_for_the_relabelled_goal(tagged):
    buf = tagged.buffer([2] * 50 + [30])  # 2-frame episodes: the only future goal is the next frame
    eps = 0.5
    sampler = TransitionSampler(buf, 400, RelabelConfig(keep=0, future=0.5, affordance=0, rollout=0.5),
                                RewardConfig(epsilon=eps), generator=torch.Generator().manual_seed(0))
    b = sampler.sample()
    dist = torch.linalg.vector_norm(b[NEXT_OBS_LATENT] - b[GOAL_LATENT], dim=1)
    assert torch.equal(b[REWARD], -(dist > eps).float())
    short = b[OBS_LATENT][:, 0] < 50
    futures = slice(0, 200)
    assert (b[REWARD][futures][short[futures]] == 0).all()  # goal = z_{t+1}: reached
    assert (b[REWARD] == -1).any() and (b[DONE] == 0).all()
    assert b[ACTION].shape == (400, 2) and b[OBS_LATENT].shape == (400, 4)


def test_terminate_on_goal_sets_done(tagged):
    buf = tagged.buffer([2] * 20)
    sampler = TransitionSampler(buf, 64, RelabelConfig(keep=0, future=1.0, affordance=0),
                                RewardConfig(epsilon=0.5, terminate_on_goal=True))
    b = sampler.sample()
    assert (b[REWARD] == 0).all() and (b[DONE] == 1).all()


def test_config_checks():
    assert sum(RelabelConfig().counts(1023).values()) == 1023
    assert RelabelConfig().counts(10) == {"future": 4, "rollout": 0, "affordance": 4, "keep": 2}
    with pytest.raises(ValueError, match="sum to 1"):
        RelabelConfig(keep=0.5, future=0.6)
    with pytest.raises(ValueError, match="epsilon"):
        RewardConfig(epsilon=0)


def test_affordance_goals_need_a_sampler(tagged):
    with pytest.raises(UserError, match="affordance sampler"):
        TransitionSampler(tagged.buffer([5]), 8)  # the default mix has 40% affordance goals
    bad = TransitionSampler(tagged.buffer([5]), 8, affordance=lambda z0: z0[:, :2])
    with pytest.raises(UserError, match="shape"):
        bad.sample()


def test_practice_share_draws_that_part_of_each_batch_from_episodes_added_after_the_sampler(tagged):
    prior = [60] * 50  # 2,950 prior transitions beside 2 practice episodes of 9: 0.6% of a uniform batch
    buf = tagged.buffer(prior, capacity=sum(prior) + 100)
    relabel = RelabelConfig(keep=0.2, future=0.8, affordance=0.0)
    uniform = TransitionSampler(buf, 200, relabel, generator=torch.Generator().manual_seed(0))
    shared = TransitionSampler(buf, 200, relabel, generator=torch.Generator().manual_seed(0), practice_share=0.5)
    # before any practice episode the share falls back to the whole buffer: the same draws as uniform
    assert torch.equal(uniform.sample()[OBS_LATENT], shared.sample()[OBS_LATENT])
    for e in (50, 51):
        buf.add_episode(tagged.episode(e, 10), torch.zeros(10, 2))
    practice_rows, keep_rows = [], []
    for _ in range(20):
        b = shared.sample()
        from_practice = b[OBS_LATENT][:, 0] >= 50
        practice_rows.append(int(from_practice.sum()))
        keep_rows.append(int(from_practice[shared.rows["keep"]].sum()))
        assert (b[OBS_LATENT][from_practice, 1] < 9).all()  # transitions only: never an episode's last frame
    # 100 of 200 rows are practice's, plus the few the uniform rows draw there; every goal source gets its part
    assert all(100 <= n <= 110 for n in practice_rows)
    assert all(18 <= n <= 24 for n in keep_rows)  # the keep rows are 40 of 200
    assert sum(int((uniform.sample()[OBS_LATENT][:, 0] >= 50).sum()) for _ in range(20)) < 100
    with pytest.raises(UserError, match=r"in \[0, 1\]"):
        TransitionSampler(buf, 8, relabel, practice_share=1.5)
