"""Independent random streams per episode seed.

Each consumer of randomness in an episode has its own stream, derived from the
episode's seed, so that (for example) a controller that draws more random
numbers does not change the fire or the image noise.
"""

from __future__ import annotations

import enum

import numpy as np


class Stream(enum.IntEnum):
    FIRE = 0
    POSES = 1
    NOISE = 2
    POLICY = 3
    FILTER = 4
    TRAINING_ERROR_RATE = 5  # a training episode's image error rate, drawn in train.error_rate_range


def rng_for(seed: int, stream: Stream) -> np.random.Generator:
    """The generator of one stream of an episode seed (the seed's ``stream``-th spawned child)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(int(stream),)))
