"""Every seed a run derives from its one `seed=`: here and nowhere else, so no two streams collide
by accident and a reader sees at a glance which randomness follows from what.

The values are part of the product's reproducibility (a run's weights follow from them bit for
bit); changing one changes every run's results.
"""

from __future__ import annotations

import numpy as np

STREAMS = {
    "afford.sampling": 1,      # the PixelCNN trainer's sampling generator
    "offline.batches": 2,      # the offline phase's replay-batch generator
    "offline.init": 3,         # global torch RNG before the AWAC policy is built
    "online.batches": 4,       # the online phase's replay-batch generator
    "online.init": 5,          # global torch RNG before an online policy is built from scratch
    "offline.prior_goals": 7,  # affordance goals presampled for the prior episodes
}
"""Offsets from the run's seed of the generators the phases own."""

def phase(seed: int, index: int) -> int:
    """The global-RNG seed at the start of the `index`-th phase of a run."""
    return seed * 100 + index


def stream(seed: int, name: str) -> int:
    """The seed of the generator `name` (a key of STREAMS)."""
    return seed + STREAMS[name]


def scene_goals(seed: int, scene: int) -> int:
    """The seed of the affordance goals sampled for an online scene."""
    return seed * 1000 + scene % 1000


def episode(seed: int, index: int) -> int:
    """The action-noise seed of online episode `index` of a run."""
    return int(np.uint32((seed * 1_000_003 + index * 7919 + 17) % 2**32))


def rank(seed: int, index: int) -> int:
    """The batch seed of data-parallel rank `index` > 0 of a training phase whose own seed is `seed`
    (accelerate launch; rank 0 keeps `seed`, so one process gives the single-process run)."""
    return int(np.uint32((seed * 2_000_003 + index * 104_729 + 29) % 2**32))


def seed_at(seed: int, phase: str, purpose: str) -> None:
    """Seed the global RNGs for one use (e.g. a model's initial weights) from (seed, phase, purpose) alone.

    Called right before the use, so what it draws cannot depend on what ran before it in the process:
    loading an earlier phase's model from disk (a resumed run) or finding it in memory (an uninterrupted
    one) consumes random numbers differently.
    """
    import random
    import zlib

    import torch

    s = int(np.random.SeedSequence([seed, zlib.crc32(phase.encode()), zlib.crc32(purpose.encode())]).generate_state(1)[0])
    random.seed(s)
    np.random.seed(s)
    torch.manual_seed(s)
