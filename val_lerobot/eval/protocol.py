"""The evaluation protocol's two rules: which scenes a reported result uses, and its interval.

Scenes: the first `count` seeds of EVALUATION_SEEDS (1,900,000 on) whose reset affords every task
of the table; development and tuning use DEVELOPMENT_SEEDS only, so a reported scene is one nobody
has looked at while tuning. Intervals: a paired bootstrap over units (scene x seed), never over the
episodes inside a unit, which share a scene and a policy and so are not independent.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from val_lerobot.errors import UserError
from val_lerobot.eval.goals import scenes_affording
from val_lerobot.sim.splits import EVALUATION_SEEDS


def evaluation_scenes(env, tasks: Sequence[str], count: int, start: int = EVALUATION_SEEDS.start,
                      tries: int = 1000) -> list[int]:
    """The first `count` scene seeds from `start` (an evaluation seed) that afford every one of `tasks`."""
    if start not in EVALUATION_SEEDS:
        raise UserError(f"evaluation scenes start at a seed in {EVALUATION_SEEDS.start}..{EVALUATION_SEEDS.stop - 1}, "
                        f"got {start}")
    found = scenes_affording(env, tasks, range(start, min(start + tries, EVALUATION_SEEDS.stop)), count)
    if len(found) < count:
        raise UserError(f"only {len(found)} of the {tries} evaluation scenes from {start} afford all of "
                        f"{', '.join(tasks)}; expected {count}")
    return found


def paired_bootstrap(a: Sequence[float], b: Sequence[float], resamples: int = 10_000, seed: int = 0,
                     level: float = 0.95) -> dict[str, float]:
    """Mean of a - b over paired units and its percentile interval, resampling the units with replacement."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape or a.ndim != 1 or len(a) == 0:
        raise ValueError(f"expected two equal-length non-empty 1-d sequences, got shapes {a.shape} and {b.shape}")
    d = a - b
    rng = np.random.default_rng(seed)
    means = d[rng.integers(0, len(d), size=(resamples, len(d)))].mean(axis=1)
    tail = (1 - level) / 2
    lo, hi = np.quantile(means, [tail, 1 - tail])
    return {"mean": float(d.mean()), "low": float(lo), "high": float(hi), "units": int(len(d))}
