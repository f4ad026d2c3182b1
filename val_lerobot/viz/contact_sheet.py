"""A PNG contact sheet of an episode: frames over time, the action under each, the task on top."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from val_lerobot import constants as K
from val_lerobot.viz.figure import save_figure
from val_lerobot.viz.episode import EpisodeView


def pick_frames(length: int, max_frames: int) -> np.ndarray:
    """Evenly spaced frame indices that always include the first and the last frame."""
    if length <= max_frames:
        return np.arange(length)
    return np.unique(np.linspace(0, length - 1, max_frames).round().astype(int))


def contact_sheet(episodes: list[EpisodeView], path: Path, max_frames: int = 12, scale: int = 3) -> Path:
    """Write one row of frames per episode (first camera), each captioned with t and the action."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = max(min(max_frames, ep.length) for ep in episodes)
    fig, axes = plt.subplots(
        len(episodes), cols, figsize=(cols * 0.5 * scale, len(episodes) * 0.68 * scale), squeeze=False
    )
    for row, ep in zip(axes, episodes):
        cam = next(iter(ep.images))
        frames = pick_frames(ep.length, cols)
        actions = ep.vectors.get(K.ACTION)
        for ax, t in zip(row, frames):
            ax.imshow(ep.images[cam][t], interpolation="nearest")
            caption = f"t={t}"
            if actions is not None:
                caption += "\n" + " ".join(f"{v:+.1f}" for v in actions[t])
            ax.set_xlabel(caption, fontsize=6.5, family="monospace")
        for ax in row:
            ax.set_xticks([])
            ax.set_yticks([])
            if not ax.images:
                ax.axis("off")
        seed = f", scene {ep.scene_seed}" if ep.scene_seed is not None else ""
        row[0].set_title(
            f"episode {ep.index}: {ep.task!r} ({ep.length} frames @ {ep.fps} Hz{seed})",
            fontsize=8,
            loc="left",
        )
    action_names = " ".join(K.ACTION_NAMES)
    fig.suptitle(f"frames over time; caption: t and action ({action_names})", fontsize=8)
    return save_figure(fig, path)
