import numpy as np
import pytest

from val_lerobot import constants as K
from val_lerobot.datasets.frames import load_frames
from val_lerobot.datasets.open import open_dataset
from val_lerobot.errors import UserError
from val_lerobot.testing.synthetic_dataset import make_synthetic_dataset


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    return make_synthetic_dataset(tmp_path_factory.mktemp("frames") / "ds")


def test_frames_match_lerobot_loader(synthetic):
    table = load_frames(synthetic)
    ds = open_dataset(synthetic)
    assert len(table) == len(ds) == 11
    for i in range(len(ds)):
        item = ds[i]
        expected = np.rint(item[K.OBS_IMAGE].numpy().transpose(1, 2, 0) * 255).astype(np.uint8)
        np.testing.assert_array_equal(table.images[i], expected)
        np.testing.assert_array_equal(table.vectors[K.ACTION][i], item[K.ACTION].numpy())
        assert table.episode_index[i] == item["episode_index"].item()
        assert table.frame_index[i] == item["frame_index"].item()
        assert table.vectors[K.SCENE_SEED][i, 0] == item[K.SCENE_SEED].item()


def test_episode_bounds(synthetic):
    table = load_frames(synthetic)
    np.testing.assert_array_equal(table.episode_starts, [0] * 6 + [6] * 5)
    np.testing.assert_array_equal(table.episode_ends, [6] * 6 + [11] * 5)


def test_missing_camera_is_named(synthetic):
    with pytest.raises(UserError, match="no camera feature 'observation.images.wrist'.*observation.images.front"):
        load_frames(synthetic, image_key="observation.images.wrist")
