"""The feature schema and the episode -> frames layout."""

import numpy as np
import pytest
from val_lerobot.testing.datasets import synthetic_episode

from val_lerobot import constants as K
from val_lerobot.datasets.features import collect_features, episode_columns
from val_lerobot.errors import UserError

NAMES = ["a", "b", "c"]


def test_schema_dtypes_shapes_and_names():
    f = collect_features(48, NAMES)
    assert f[K.OBS_IMAGE] == {"dtype": "image", "shape": (48, 48, 3), "names": ["height", "width", "channels"]}
    assert f[K.OBS_STATE]["dtype"] == "float32" and f[K.OBS_STATE]["names"] == K.STATE_NAMES
    assert f[K.ACTION]["shape"] == (4,) and f[K.ACTION]["names"] == K.ACTION_NAMES
    assert f[K.OBS_ENV_STATE] == {"dtype": "float32", "shape": (3,), "names": NAMES}
    for key in (K.SCENE_SEED, K.SCENE_SPLIT):
        assert f[key] == {"dtype": "int64", "shape": (1,), "names": None}
    assert f[K.REWARD]["dtype"] == "float32" and f[K.DONE]["dtype"] == "bool"
    assert collect_features(64, NAMES, video=True)[K.OBS_IMAGE]["dtype"] == "video"


def test_episode_has_final_observation_and_placeholder_action(rng):
    ep = synthetic_episode(rng, 5, scene_seed=1_000_007, n_env=3)
    cols = episode_columns(ep, "heldout", collect_features(48, NAMES))
    assert len(cols[K.OBS_IMAGE]) == 6  # o_0..o_5
    np.testing.assert_array_equal(cols[K.OBS_IMAGE][-1], ep.images[-1])
    np.testing.assert_array_equal(cols[K.ACTION][:5], ep.actions)
    assert not cols[K.ACTION][5].any() and cols[K.REWARD][5, 0] == 0.0
    assert cols[K.DONE][:, 0].tolist() == [False] * 5 + [True]
    assert (cols[K.SCENE_SEED] == 1_000_007).all() and (cols[K.SCENE_SPLIT] == K.SPLIT_IDS["heldout"]).all()


def test_bad_episode_is_refused_with_the_feature_named(rng):
    features = collect_features(48, NAMES)
    ep = synthetic_episode(rng, 3, scene_seed=0, n_env=4)
    with pytest.raises(UserError, match="observation.environment_state.*expected \\(3,\\)"):
        episode_columns(ep, "train", features)
    ep = synthetic_episode(rng, 3, scene_seed=0, n_env=3)
    ep.observations[K.ENV_OBS_STATE][1, 2] = np.nan
    with pytest.raises(UserError, match="observation.state.*NaN"):
        episode_columns(ep, "train", features)
