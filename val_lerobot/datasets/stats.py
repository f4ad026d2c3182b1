"""Per-episode feature statistics in LeRobot's stats layout, computed with numpy alone.

LeRobot stores, per feature, min / max / mean / std / count and the quantiles q01, q10, q50,
q90, q99 (`meta/stats.json` aggregates them over episodes, `meta/episodes/` keeps each
episode's). Vectors get one value per component, shape (D,); camera frames one per colour
channel, shape (3, 1, 1), on the [0, 1] scale LeRobot normalises images to.

# Note: LeRobot estimates quantiles from running histograms and subsamples long episodes'
# frames; we compute exact quantiles over every frame (episodes are <= ~100 frames). Same keys,
# shapes and meaning; the quantile values can differ in the last digits from LeRobot's estimate.
This module avoids importing LeRobot (and so torch) in every collection worker.
"""

from __future__ import annotations

import numpy as np

QUANTILES = {"q01": 0.01, "q10": 0.10, "q50": 0.50, "q90": 0.90, "q99": 0.99}
"""LeRobot's default quantile keys."""


def _stats(x: np.ndarray) -> dict[str, np.ndarray]:
    """Stats over axis 0 of a (N, D) float64 array."""
    out = {
        "min": x.min(axis=0),
        "max": x.max(axis=0),
        "mean": x.mean(axis=0),
        "std": x.std(axis=0),
        "count": np.array([x.shape[0]]),
    }
    q = np.quantile(x, list(QUANTILES.values()), axis=0)
    out.update({name: q[i] for i, name in enumerate(QUANTILES)})
    return out


def vector_stats(values: np.ndarray) -> dict[str, np.ndarray]:
    """Stats of a per-frame vector or scalar feature: values (N, D) or (N,) -> each stat (D,) or (1,)."""
    x = np.asarray(values, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    return _stats(x.reshape(x.shape[0], -1))


def image_stats(frames: np.ndarray) -> dict[str, np.ndarray]:
    """Per-channel stats of uint8 frames (N, H, W, C) on the [0, 1] scale: each stat (C, 1, 1)."""
    n, h, w, c = frames.shape
    pixels = frames.reshape(n * h * w, c).astype(np.float64) / 255.0
    stats = _stats(pixels)
    out = {k: v.reshape(c, 1, 1) for k, v in stats.items() if k != "count"}
    out["count"] = np.array([n])  # LeRobot counts frames, not pixels
    return out


def episode_stats(columns: dict[str, np.ndarray], features: dict[str, dict]) -> dict[str, dict[str, np.ndarray]]:
    """Stats of every non-string feature of one episode's frame columns."""
    out = {}
    for key, col in columns.items():
        dtype = features[key]["dtype"]
        if dtype == "string":
            continue
        out[key] = image_stats(col) if dtype in ("image", "video") else vector_stats(col)
    return out
