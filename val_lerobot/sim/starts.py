"""Where the hand starts an episode: the new scene's initial-state distribution p_new(s_0).

By default every reset puts the hand at the same home pose, so in a given scene a deterministic
policy repeats one trajectory: 50 evaluation episodes differ only by their goal images, and
per-scene success comes out near 0 or near 1 (lab/notes/headline-history.md, "Random starts"). With
`start_noise` > 0 each episode starts the hand at a uniform offset within +-start_noise m per axis
of home. The offset is drawn from a seed of the episode's own, so the same episode (an evaluation
goal, a practice episode's index) starts at the same place in every process, checkpoint and
resumed run.
"""

from __future__ import annotations

import numpy as np

MAX_HAND_OFFSET = 0.1
"""Largest start offset of the hand from home per axis (m): the env refuses a larger one."""
START_SEED_OFFSET = 0x5EED
"""Mixed into every start seed, so that starts do not share a stream with the episode's other draws."""


def hand_offset(start_noise: float, *seed: int) -> np.ndarray | None:
    """The hand's start offset (3,) in m for the episode keyed by `seed` (one or more ints), uniform in
    [-start_noise, start_noise] per axis; None when start_noise is 0 (the home pose)."""
    if start_noise <= 0:
        return None
    rng = np.random.default_rng([START_SEED_OFFSET, *(int(s) % 2**32 for s in seed)])
    return rng.uniform(-start_noise, start_noise, size=3)
