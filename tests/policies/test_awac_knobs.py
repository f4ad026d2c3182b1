"""The recipe's AWAC settings: offline.policy.* builds the policy, online.policy.* changes only what it names."""

import pytest

from val_lerobot.errors import ArgsError
from val_lerobot.policies.awac.configuration_awac import AWACConfig
from val_lerobot.policies.awac.knobs import AWACKnobs, PracticeKnobs, config


def test_the_knobs_are_awac_config_fields_checked_by_it():
    cfg = config(AWACKnobs(beta=1e6, critic=False, bf16=False), latent_dim=8)
    assert (cfg.beta, cfg.critic, cfg.bf16, cfg.latent_dim) == (1e6, False, False, 8)
    assert set(AWACKnobs().fields()) <= {f for f in AWACConfig.__dataclass_fields__}
    with pytest.raises(ValueError, match="beta must be > 0"):
        AWACKnobs(beta=0)
    with pytest.raises(ValueError, match="exploration_scale must be >= 0"):
        PracticeKnobs(exploration_scale=-1)


def test_practice_changes_what_it_names_and_keeps_the_rest():
    start = config(AWACKnobs(beta=1e6, critic=True))
    assert PracticeKnobs().resolve(start) == {"exploration_scale": 1.0}
    assert PracticeKnobs(beta=3, exploration_scale=0.3).resolve(start) == {"exploration_scale": 0.3, "beta": 3}
    assert PracticeKnobs(critic=False).resolve(start) == {"exploration_scale": 1.0, "critic": False}


def test_advantage_weights_without_critics_are_refused_once_whoever_dropped_them():
    with pytest.raises(ArgsError, match="online.policy.critic=false trains none"):
        PracticeKnobs(beta=3, critic=False)
    practice = PracticeKnobs(beta=3)
    with pytest.raises(ArgsError, match="offline.policy.critic=false trains none"):
        practice.resolve(AWACKnobs(critic=False))
    with pytest.raises(ArgsError, match="the offline policy was trained without them"):
        practice.resolve(config(AWACKnobs(critic=False)))  # a saved policy (offline.path)
    assert PracticeKnobs(beta=3, critic=True).resolve(config(AWACKnobs(critic=False)))["critic"] is True
