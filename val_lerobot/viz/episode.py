"""One dataset episode as plain numpy arrays, the common input of every visualization."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from val_lerobot import constants as K
from val_lerobot.errors import UserError


@dataclass
class EpisodeView:
    """The frames of one episode, uint8 images and float vectors, with its labels."""

    index: int
    fps: int
    task: str
    images: dict[str, np.ndarray]  # camera key -> (T, H, W, 3) uint8
    vectors: dict[str, np.ndarray]  # feature key -> (T, D) float32
    names: dict[str, list[str]] = field(default_factory=dict)  # feature key -> component names
    scene_seed: int | None = None

    @property
    def length(self) -> int:
        return len(next(iter(self.vectors.values()))) if self.vectors else 0


def _to_uint8_hwc(img) -> np.ndarray:
    """LeRobot returns camera frames as float CHW in [0, 1]; PNG-stored frames round-trip exactly."""
    a = img.numpy() if hasattr(img, "numpy") else np.asarray(img)
    if a.ndim == 3 and a.shape[0] in (1, 3) and a.shape[-1] not in (1, 3):
        a = np.transpose(a, (1, 2, 0))
    if a.dtype != np.uint8:
        a = np.clip(np.rint(a * 255.0), 0, 255).astype(np.uint8)
    return a


def load_episode(ds, episode_index: int) -> EpisodeView:
    """Read every frame of `episode_index` from a LeRobotDataset."""
    n = ds.meta.total_episodes
    if not 0 <= episode_index < n:
        raise UserError(f"episode {episode_index} does not exist: the dataset has episodes 0..{n - 1}")
    ep = ds.meta.episodes[episode_index]
    start, stop = int(ep["dataset_from_index"]), int(ep["dataset_to_index"])
    cams = list(ds.meta.camera_keys)
    vec_keys = [
        k
        for k, ft in ds.meta.features.items()
        if ft["dtype"] in ("float32", "float64", "int64", "bool") and k in (K.ACTION, K.OBS_STATE, K.OBS_ENV_STATE, K.REWARD)
    ]
    images: dict[str, list] = {c: [] for c in cams}
    vectors: dict[str, list] = {k: [] for k in vec_keys}
    task, seed = "", None
    for i in range(start, stop):
        try:
            item = ds[i]
        except (OSError, ValueError, KeyError, IndexError, RuntimeError) as e:  # e.g. a frame that is not a PNG
            raise UserError(f"frame {i} (episode {episode_index}) of {ds.root} cannot be read "
                            f"({type(e).__name__}: {' '.join(str(e).split())[:200]})") from e
        for c in cams:
            images[c].append(_to_uint8_hwc(item[c]))
        for k in vec_keys:
            vectors[k].append(np.atleast_1d(np.asarray(item[k], dtype=np.float32)))
        task = item.get("task", task)
        if seed is None and K.SCENE_SEED in item:
            seed = int(np.asarray(item[K.SCENE_SEED]).reshape(-1)[0])
    names = {}
    for k in vec_keys:
        raw = ds.meta.features[k].get("names")
        if isinstance(raw, dict):
            raw = next(iter(raw.values()), None)
        if isinstance(raw, list) and all(isinstance(x, str) for x in raw):
            names[k] = raw
    return EpisodeView(
        index=episode_index,
        fps=int(ds.fps),
        task=str(task),
        images={c: np.stack(v) for c, v in images.items() if v},
        vectors={k: np.stack(v) for k, v in vectors.items() if v},
        names=names,
        scene_seed=seed,
    )
