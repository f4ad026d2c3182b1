"""Scene-seed splits and the object-geometry split.

Prior data and offline training use TRAIN_SEEDS; online fine-tuning and evaluation use
HELDOUT_SEEDS. Scenes of training seeds draw their object only from TRAIN_GEOMETRIES; scenes of
held-out seeds draw only from HELDOUT_GEOMETRIES, so evaluation objects include shapes never seen
in the prior data.
"""

from __future__ import annotations

from val_lerobot.errors import ArgsError
from val_lerobot.sim.objects import N_GEOMETRIES

TRAIN_SEEDS = range(0, 1_000_000)
"""Scene seeds of the training split (prior data, offline training)."""
HELDOUT_SEEDS = range(1_000_000, 2_000_000)
"""Scene seeds of the held-out split (online fine-tuning, evaluation)."""
DEVELOPMENT_SEEDS = range(1_000_000, 1_900_000)
"""Held-out scenes for development: tuning, diagnostics, the recipes' default practice scenes."""
EVALUATION_SEEDS = range(1_900_000, 2_000_000)
"""Held-out scenes kept for reported results (eval/protocol.py picks them by rule); never tuned on."""

HELDOUT_GEOMETRIES: tuple[int, ...] = tuple(i for i in range(N_GEOMETRIES) if i % 5 == 4)
"""Object geometry ids never used by training-seed scenes (every fifth id: 24 of 120)."""
TRAIN_GEOMETRIES: tuple[int, ...] = tuple(i for i in range(N_GEOMETRIES) if i % 5 != 4)
"""Object geometry ids used by training-seed scenes."""

__all__ = [
    "DEVELOPMENT_SEEDS",
    "EVALUATION_SEEDS",
    "HELDOUT_GEOMETRIES",
    "HELDOUT_SEEDS",
    "N_GEOMETRIES",
    "TRAIN_GEOMETRIES",
    "TRAIN_SEEDS",
    "geometries_of",
    "split_of",
]


def split_of(seed: int) -> str:
    """"train" or "heldout" for a scene seed; ArgsError (a ValueError) outside both ranges."""
    if seed in TRAIN_SEEDS:
        return "train"
    if seed in HELDOUT_SEEDS:
        return "heldout"
    raise ArgsError(
        f"scene seed {seed} is outside the known splits: train {TRAIN_SEEDS.start}..{TRAIN_SEEDS.stop - 1}, "
        f"heldout {HELDOUT_SEEDS.start}..{HELDOUT_SEEDS.stop - 1}"
    )


def geometries_of(split: str) -> tuple[int, ...]:
    """Object geometry ids a scene of this split may draw from."""
    return TRAIN_GEOMETRIES if split == "train" else HELDOUT_GEOMETRIES
