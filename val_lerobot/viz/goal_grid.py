"""A labelled PNG grid of imagined goals: a row per scene, its first frame, then K decoded goals."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from val_lerobot.viz.figure import save_figure


def goal_grid(initial: np.ndarray, goals: np.ndarray, scenes: list[int], path: str | Path, title: str = "",
              scale: float = 1.2) -> Path:
    """Write the grid: initial uint8 (S, H, W, 3), goals uint8 (S, K, H, W, 3), scene seeds (S,).

    Row labels name the scene seed; column titles say "first frame" and "goal 1".."goal K".
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    S, K = goals.shape[:2]
    if initial.shape[0] != S or len(scenes) != S:
        raise ValueError(f"{initial.shape[0]} first frames, {S} rows of goals and {len(scenes)} scene seeds")
    fig, axes = plt.subplots(S, K + 1, figsize=((K + 1) * scale, S * scale + 0.5), squeeze=False)
    for r in range(S):
        for c in range(K + 1):
            ax = axes[r][c]
            ax.imshow(initial[r] if c == 0 else goals[r, c - 1], interpolation="nearest")
            ax.set_xticks([])
            ax.set_yticks([])
            if r == 0:
                ax.set_title("first frame" if c == 0 else f"goal {c}", fontsize=8)
        axes[r][0].set_ylabel(f"scene {scenes[r]}", fontsize=8)
        for side in ("left", "right", "top", "bottom"):
            axes[r][0].spines[side].set_linewidth(2.0)
    if title:
        fig.suptitle(title, fontsize=9)
    return save_figure(fig, path)
