"""Per-trial random streams: a trial's numbers depend only on (experiment seed, trial index).

Every trial ``i`` of an experiment with base seed ``seed`` draws from
``numpy.random.SeedSequence(entropy=seed, spawn_key=(i,))``, whatever chunk it runs in,
so results do not depend on chunk size, chunk order or thread count.  Conditions of one
experiment share these seeds (common random numbers), which makes comparisons paired.
"""

from __future__ import annotations

import numpy as np


def trial_seed(seed: int, trial: int) -> np.random.SeedSequence:
    """Return the SeedSequence of trial ``trial`` of an experiment seeded with ``seed``."""
    if seed < 0 or trial < 0:
        raise ValueError(f"seed and trial must be >= 0, got seed={seed}, trial={trial}")
    return np.random.SeedSequence(entropy=seed, spawn_key=(trial,))


def trial_seeds(seed: int, first: int, count: int) -> list[np.random.SeedSequence]:
    """Return the SeedSequences of trials ``first .. first + count - 1``."""
    return [trial_seed(seed, i) for i in range(first, first + count)]


def stream(seq: np.random.SeedSequence, purpose: int) -> np.random.Generator:
    """Return an independent Generator for one ``purpose`` (an int tag) of one trial.

    Different purposes (task randomness, agent randomness, ...) get independent streams,
    so e.g. two agents on the same trial see the same task randomness.
    """
    child = np.random.SeedSequence(entropy=seq.entropy, spawn_key=(*seq.spawn_key, purpose))
    return np.random.Generator(np.random.PCG64(child))


# Purpose tags, shared by every simulator so that streams line up across agents.
TASK = 0
AGENT = 1
EVALUATION = 2  # tie-breaking in the giant swing's greedy evaluation episodes
INITIAL = 3  # a domain's random initial states (the acrobot's initial_state=random)
