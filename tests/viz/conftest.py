import numpy as np
import pytest

from val_lerobot import constants as K


def build_tiny_dataset(root, episodes=2, length=6, size=48, seed=0):
    """A 2-episode LeRobot v3.0 dataset of random 48x48 frames, with the frames it holds."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    features = {
        K.OBS_IMAGE: {"dtype": "image", "shape": (size, size, 3), "names": ["height", "width", "channels"]},
        K.OBS_STATE: {"dtype": "float32", "shape": (4,), "names": K.STATE_NAMES},
        K.ACTION: {"dtype": "float32", "shape": (4,), "names": K.ACTION_NAMES},
        K.SCENE_SEED: {"dtype": "int64", "shape": (1,), "names": None},
    }
    ds = LeRobotDataset.create("local/tiny", fps=K.CONTROL_HZ, features=features, root=root, use_videos=False)
    rng = np.random.default_rng(seed)
    frames = []
    for ep in range(episodes):
        ep_frames = rng.integers(0, 256, (length, size, size, 3), dtype=np.uint8)
        frames.append(ep_frames)
        for t in range(length):
            ds.add_frame(
                {
                    K.OBS_IMAGE: ep_frames[t],
                    K.OBS_STATE: rng.standard_normal(4).astype(np.float32),
                    K.ACTION: rng.uniform(-1, 1, 4).astype(np.float32),
                    K.SCENE_SEED: np.array([100 + ep], dtype=np.int64),
                    "task": f"play {ep}",
                }
            )
        ds.save_episode()
    ds.finalize()
    return frames


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("data") / "tiny"
    frames = build_tiny_dataset(root)
    return root, frames
