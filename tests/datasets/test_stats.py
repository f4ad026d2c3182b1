"""Our per-episode stats have LeRobot's layout and agree with LeRobot's own computation."""

import numpy as np

from val_lerobot import constants as K
from val_lerobot.datasets.features import collect_features, episode_columns
from val_lerobot.datasets.stats import episode_stats
from val_lerobot.testing.datasets import synthetic_episode


def test_same_keys_shapes_and_values_as_lerobot(rng, tmp_path):
    from PIL import Image
    from lerobot.datasets.compute_stats import compute_episode_stats

    features = collect_features(48, ["a", "b", "c", "d", "e"])
    cols = episode_columns(synthetic_episode(rng, 30, scene_seed=3), "train", features)
    ours = episode_stats(cols, features)
    # LeRobot reads camera frames from image files.
    paths = []
    for i, frame in enumerate(cols[K.OBS_IMAGE]):
        paths.append(str(tmp_path / f"{i}.png"))
        Image.fromarray(frame).save(paths[-1])
    theirs = compute_episode_stats({**cols, K.OBS_IMAGE: paths}, features)
    assert ours.keys() == theirs.keys()
    for key in ours:
        assert ours[key].keys() == theirs[key].keys(), key
        for stat in ours[key]:
            a, b = np.asarray(ours[key][stat], float), np.asarray(theirs[key][stat], float)
            if key == K.OBS_IMAGE and stat == "std":
                # LeRobot 0.4.4 squares uint8 pixels (overflow), so its image std is ~0; ours is right.
                true_std = (cols[key].reshape(-1, 3) / 255.0).std(axis=0)
                np.testing.assert_allclose(a.reshape(3), true_std, rtol=1e-9)
                assert (b < 0.01).all() and (a > 0.2).all()  # uniform noise: std ~0.29
                continue
            assert a.shape == b.shape, (key, stat)
            if stat.startswith("q") and key == K.DONE:
                continue  # quantiles of a 0/1 flag: interpolation conventions alone decide them
            if stat.startswith("q"):
                # LeRobot estimates quantiles from histograms; with 31 frames the tails differ most.
                span = np.asarray(theirs[key]["max"], float) - np.asarray(theirs[key]["min"], float)
                frac = 0.15 if stat in ("q01", "q99") else 0.06
                assert (np.abs(a - b) <= frac * span + 1e-9).all(), (key, stat, a, b)
            else:
                np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-7, err_msg=f"{key}/{stat}")
