"""Goal relabelling: the mix of goal sources holds, rewards are recomputed, batches are well formed."""

from __future__ import annotations

import pytest
import torch

from val_lerobot.constants import ACTION, DISCOUNT, DONE, GOAL_LATENT, NEXT_OBS_LATENT, OBS_LATENT, REWARD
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


def _by_hand(episode_lengths, z, goal, n, eps, gamma, terminate_on_goal=False):
    """n-step reward, done, next frame index and discount of one row, by a plain loop."""
    ep, t = int(z[0]), int(z[1])
    last = episode_lengths[ep] - 1
    total, k, done = 0.0, 0, False
    while k < n and t + k < last and not done:
        nxt = torch.tensor([ep, t + k + 1, 0.0, 0.0])
        r = 0.0 if torch.linalg.vector_norm(nxt - goal) <= eps else -1.0
        total += gamma**k * r
        done = terminate_on_goal and r == 0.0
        k += 1
    return total, float(done), t + k, gamma**k


@pytest.mark.parametrize("terminate_on_goal", [False, True])
def test_n_step_rows_sum_the_relabelled_rewards_up_to_the_episode_end(tagged, terminate_on_goal):
    lengths = [2, 3, 7, 12, 25]
    buf = tagged.buffer(lengths)
    n, eps, gamma = 5, 0.5, 0.9
    sampler = TransitionSampler(buf, 300, RelabelConfig(keep=0, future=0.7, affordance=0, rollout=0.3),
                                RewardConfig(epsilon=eps, terminate_on_goal=terminate_on_goal),
                                generator=torch.Generator().manual_seed(0), n_step=n, discount=gamma)
    b = sampler.sample()
    ks = set()
    for i in range(300):
        r, d, t_next, disc = _by_hand(lengths, b[OBS_LATENT][i], b[GOAL_LATENT][i], n, eps, gamma, terminate_on_goal)
        assert b[REWARD][i].item() == pytest.approx(r, abs=1e-6)
        assert b[DONE][i].item() == d
        assert b[NEXT_OBS_LATENT][i, :2].tolist() == [b[OBS_LATENT][i, 0].item(), t_next]
        assert b[DISCOUNT][i].item() == pytest.approx(disc, rel=1e-6)
        ks.add(t_next - int(b[OBS_LATENT][i, 1]))
    assert ks == {1, 2, 3, 4, 5}  # truncated at episode ends (and, with termination, at the goal)
    assert (b[REWARD] < -1).any() and (b[REWARD] == 0).any()


def test_one_step_batches_have_no_discount_key_and_n_step_must_be_positive(tagged):
    buf = tagged.buffer([6, 9])
    b = TransitionSampler(buf, 16, RelabelConfig(keep=0, future=1.0, affordance=0)).sample()
    assert DISCOUNT not in b
    with pytest.raises(UserError, match="n_step"):
        TransitionSampler(buf, 16, RelabelConfig(keep=0, future=1.0, affordance=0), n_step=0)


def test_recent_fraction_draws_that_share_of_each_batch_from_the_online_episodes(tagged):
    buf = tagged.buffer([20] * 50, capacity=2000)  # prior data: 50 episodes, 950 transitions
    first_online = buf.next_episode_id
    mix = RelabelConfig(keep=0.0, future=1.0, affordance=0.0, rollout=0.0)
    sampler = TransitionSampler(buf, 400, mix, generator=torch.Generator().manual_seed(0),
                                recent_fraction=0.5, recent_from=first_online)
    before = sampler.sample()[OBS_LATENT][:, 0]  # no online episode yet: uniform over the prior data
    assert before.max() < 50 and before.unique().numel() > 30
    for e in range(2):  # 2 online episodes: 38 of 988 transitions (~4% of a uniform batch)
        buf.add_episode(tagged.episode(100 + e, 20), torch.zeros(20, 2))
    shares = []
    for _ in range(20):
        z = sampler.sample()[OBS_LATENT]
        online = z[:, 0] >= 100
        shares.append(online.float().mean())
        # the online rows are spread over the batch, not stacked at one end
        assert online[:200].any() and online[200:].any()
    share = torch.stack(shares).mean()
    assert abs(share - (0.5 + 0.5 * 38 / 988)) < 0.02
    only_online = TransitionSampler(buf, 64, mix, generator=torch.Generator().manual_seed(1),
                                    recent_fraction=1.0, recent_from=first_online)
    assert (only_online.sample()[OBS_LATENT][:, 0] >= 100).all()  # every row from the online episodes
    with pytest.raises(UserError, match="recent_fraction must be in"):
        TransitionSampler(buf, 8, mix, recent_fraction=1.5)
