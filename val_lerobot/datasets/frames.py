"""A whole LeRobot dataset in memory as arrays: the training data path for small images.

48x48 frames are 6.9 kB each, so even the paper's 400k frames (2.8 GB) fit in memory. Reading
the parquet files directly and decoding the PNG bytes with OpenCV in threads is far faster than
`LeRobotDataset.__getitem__` per frame, and sampling batches from arrays with a seeded
`torch.Generator` makes training exactly resumable (the generator state is the data position).
The result is checked against LeRobot's own loader in tests.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pyarrow.parquet as pq

from val_lerobot import constants as K
from val_lerobot.datasets.open import check_dataset_root
from val_lerobot.errors import UserError


@dataclass
class FrameTable:
    """Every frame of a dataset, ordered by global frame index."""

    images: np.ndarray
    """(N, H, W, 3) uint8 camera frames."""
    episode_index: np.ndarray
    """(N,) int64 episode of each frame."""
    frame_index: np.ndarray
    """(N,) int64 position of each frame within its episode."""
    vectors: dict[str, np.ndarray]
    """Other numeric features, (N, D) each (actions, state, env state, scene seed...)."""
    image_key: str
    """The camera feature the images came from."""

    def __len__(self) -> int:
        return len(self.episode_index)

    @property
    def episode_starts(self) -> np.ndarray:
        """(N,) global index of the first frame of each frame's episode."""
        return np.arange(len(self)) - self.frame_index

    @property
    def episode_ends(self) -> np.ndarray:
        """(N,) global index one past the last frame of each frame's episode."""
        first = self.episode_starts
        change = np.flatnonzero(np.diff(self.episode_index)) + 1
        bounds = np.concatenate([[0], change, [len(self)]])
        lengths = np.diff(bounds)
        return first + np.repeat(lengths, lengths)


def _decode_png(cell: dict, key: str, shape: tuple[int, ...], where: str = "") -> np.ndarray:
    data = cell.get("bytes") if isinstance(cell, dict) else None
    img = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_COLOR) if data else None
    if img is None:
        raise UserError(f"a frame of '{key}'{where} could not be decoded as PNG: the dataset file is damaged; "
                        "recollect or re-pull it")
    img = cv2.cvtColor(img, cv2.COLOR_BGR2RGB)
    if img.shape != tuple(shape):
        raise UserError(f"a frame of '{key}' has shape {img.shape}; the dataset declares {tuple(shape)}")
    return img


def load_frames(
    root: Path,
    image_key: str = K.OBS_IMAGE,
    vector_keys: tuple[str, ...] = (K.ACTION, K.OBS_STATE, K.OBS_ENV_STATE, K.SCENE_SEED, K.SCENE_SPLIT),
    threads: int = 4,
) -> FrameTable:
    """Load the camera frames and numeric features of a LeRobot v3.0 dataset stored as images."""
    info = check_dataset_root(root)
    features = info["features"]
    if image_key not in features:
        cams = [k for k, f in features.items() if f["dtype"] in ("image", "video")]
        raise UserError(f"{root} has no camera feature '{image_key}' (its cameras: {', '.join(cams) or 'none'})")
    if features[image_key]["dtype"] != "image":
        raise UserError(
            f"'{image_key}' in {root} is stored as {features[image_key]['dtype']}; in-memory training "
            "needs dtype 'image' (lossless PNG). Collect with video=false."
        )
    shape = tuple(features[image_key]["shape"])
    keys = [k for k in vector_keys if k in features]
    files = sorted((Path(root) / "data").glob("chunk-*/file-*.parquet"))
    if not files:
        raise UserError(f"{root}/data holds no parquet files")
    columns = [image_key, "episode_index", "frame_index", "index", *keys]
    tables = [pq.read_table(f, columns=columns) for f in files]
    cells = [c for t in tables for c in t.column(image_key).to_pylist()]
    index = np.concatenate([t.column("index").to_numpy() for t in tables])
    order = np.argsort(index, kind="stable")
    names = [(f, i) for f, t in zip(files, tables) for i in range(t.num_rows)]

    def decode(j: int) -> np.ndarray:
        f, i = names[j]
        return _decode_png(cells[j], image_key, shape, f" (row {i} of {f})")

    with ThreadPoolExecutor(max(1, threads)) as pool:  # cv2 releases the GIL while decoding
        images = np.stack(list(pool.map(decode, range(len(cells)), chunksize=256)))
    vectors = {}
    for k in keys:
        col = [t.column(k).to_numpy(zero_copy_only=False) for t in tables]
        arr = np.concatenate([np.stack(c) if c.dtype == object else c for c in col])
        vectors[k] = arr.reshape(len(arr), -1)[order]
    return FrameTable(
        images=images[order],
        episode_index=np.concatenate([t.column("episode_index").to_numpy() for t in tables])[order],
        frame_index=np.concatenate([t.column("frame_index").to_numpy() for t in tables])[order],
        vectors=vectors,
        image_key=image_key,
    )
