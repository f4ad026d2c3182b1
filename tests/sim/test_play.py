"""The scripted play policy: 50-75 steps, random order over the items, varied outcomes, seeded."""

import numpy as np
import pytest

from val_lerobot.rollout import rollout
from val_lerobot.sim.play import PLAY_MAX_STEPS, PLAY_MIN_STEPS, PlayPolicy

SCENES = [3, 4, 7, 10, 12, 14]


def _play(env, scene, seed, noise=0.1):
    policy = PlayPolicy(env, seed=seed, noise=noise)
    return policy, rollout(env, policy, policy.episode_length, scene)


def test_episode_lengths_cover_50_to_75():
    lengths = [PlayPolicy(None, seed=s).episode_length for s in range(300)]
    assert min(lengths) >= PLAY_MIN_STEPS == 50 and max(lengths) <= PLAY_MAX_STEPS == 75
    assert len(set(lengths)) > 20  # drawn across the range, not a constant


def test_play_trajectories_vary_and_change_the_scene(blind_env):
    finals, changed = [], 0
    for k, scene in enumerate(SCENES):
        policy, ep = _play(blind_env, scene, seed=100 + k)
        assert ep.num_steps == policy.episode_length
        assert PLAY_MIN_STEPS <= ep.num_steps <= PLAY_MAX_STEPS
        assert np.all(np.abs(ep.actions) <= 1.0)
        changed += bool(np.abs(ep.env_states[-1] - ep.env_states[0]).max() > 0.01)
        finals.append(ep.env_states[-1])
    assert changed >= len(SCENES) // 2, f"only {changed} of {len(SCENES)} episodes changed the scene"
    # the same scene under different seeds ends in different states
    same_scene = [_play(blind_env, SCENES[0], seed=s)[1].env_states[-1] for s in (1, 2, 3)]
    assert any(np.abs(a - b).max() > 0.01 for i, a in enumerate(same_scene) for b in same_scene[i + 1 :])


def test_play_visits_every_item_present_in_a_random_order(blind_env):
    orders = set()
    for seed in range(4):
        policy, _ = _play(blind_env, SCENES[0], seed=seed)
        p = blind_env.privileged()
        present = {n for n, here in [("handle_drawer", p.handle_drawer_present), ("button", p.button_present),
                                     ("object", p.object_present)] if here}
        first = [e for e in policy.log if e in ("handle_drawer", "button", "object")][: len(present)]
        assert set(first) == present, (policy.log, present)
        orders.add(tuple(first))
    assert len(orders) > 1, "the order of interactions never changed across seeds"


def test_play_is_deterministic_under_a_seed(blind_env):
    policy, a = _play(blind_env, SCENES[1], seed=42)
    _, b = _play(blind_env, SCENES[1], seed=42)
    again = rollout(blind_env, policy, policy.episode_length, SCENES[1])  # reset() replays the episode
    np.testing.assert_array_equal(a.actions, b.actions)
    np.testing.assert_array_equal(a.actions, again.actions)
    np.testing.assert_array_equal(a.env_states[-1], b.env_states[-1])


def test_noise_changes_the_actions(blind_env):
    _, quiet = _play(blind_env, SCENES[1], seed=5, noise=0.0)
    _, noisy = _play(blind_env, SCENES[1], seed=5, noise=0.2)
    assert not np.array_equal(quiet.actions, noisy.actions)


def test_bad_step_range_is_refused():
    with pytest.raises(ValueError, match="min_steps"):
        PlayPolicy(None, seed=0, min_steps=80, max_steps=75)
