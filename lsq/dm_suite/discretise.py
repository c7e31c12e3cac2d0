"""A dm_control suite task's tabular state: uniform bins of the declared observation components.

Per declared component (``task.observation``, in order): ``n`` uniform bins of its
declared [low, high], ``bin(x) = min(max(floor((x - low) n / (high - low)), 0), n - 1)``
(values outside the bounds fall in the end bins).  With ``n_1 .. n_m`` the bins of the m
components, the first the most significant::

    state = (...(bin_1 * n_2 + bin_2) * n_3 + ...) * n_m + bin_m
"""

from __future__ import annotations

import math

import numpy as np

from lsq.dm_suite.config import DmSuiteTaskConfig


def n_states(cfg: DmSuiteTaskConfig) -> int:
    """Return the number of discrete states."""
    return math.prod(c["bins"] for c in cfg.components)


class Discretiser:
    """Maps the components' values [n, m] (column j: component j) to state indices [n]."""

    def __init__(self, cfg: DmSuiteTaskConfig):
        components = cfg.components
        counts = np.array([c["bins"] for c in components], dtype=float)
        self.low = np.array([c["low"] for c in components])
        self.scale = counts / (np.array([c["high"] for c in components]) - self.low)
        self.top = counts - 1
        places = [math.prod(int(n) for n in counts[j + 1 :]) for j in range(len(counts))]
        # float: the bins are whole numbers and every state below 2^53, so the product is exact
        self.place = np.array(places, dtype=float)

    def __call__(self, values: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Return the state index (int64) of each row of ``values`` [n, m] (or of one
        row), written into ``out`` (int64 [n]) if given."""
        values = np.asarray(values, dtype=np.float64)
        if values.ndim == 1:
            return self(values[None, :])[0]
        index = values - self.low
        index *= self.scale
        np.floor(index, out=index)
        np.clip(index, 0, self.top, out=index)
        states = index @ self.place
        if out is None:
            return states.astype(np.int64)
        out[...] = states
        return out


def bin_of(component: dict, x) -> np.ndarray:
    """Return the bin [n] (int64) of the values ``x`` of one declared component."""
    x = np.asarray(x, dtype=np.float64)
    n, low, high = component["bins"], component["low"], component["high"]
    index = np.floor((x - low) * (n / (high - low)))
    return np.clip(index, 0, n - 1).astype(np.int64)
