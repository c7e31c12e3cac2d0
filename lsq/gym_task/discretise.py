"""A gymnasium task's tabular state: bins of the declared observation variables.

Per declared variable (``task.observation``, in order): ``bins`` uniform bins of
[low, high], ``bin(x) = min(max(floor((x - low) n / (high - low)), 0), n - 1)`` (values
outside the bounds fall in the end bins), or declared interior edges ``e_1 < ... < e_k``,
``bin(x)`` = the number of edges <= x (k + 1 bins; a value on an edge goes to the bin
above it, as Barto, Sutton and Anderson's boxes do).  With ``n_1 .. n_m`` the bins of
the m variables, the first the most significant::

    state = (...(bin_1 * n_2 + bin_2) * n_3 + ...) * n_m + bin_m
"""

from __future__ import annotations

import math

import numpy as np

from lsq.gym_task.config import GymTaskConfig


def n_states(cfg: GymTaskConfig) -> int:
    """Return the number of discrete states."""
    return math.prod(v["bins"] for v in cfg.variables)


class Discretiser:
    """Maps observations [n, dim] to state indices [n] (int64).

    Each variable's bins are ``bin_of``'s, computed the same way (the same float64
    operations, so the same bins bit for bit), with the per-call work cut to a few
    array operations a variable: the engine calls it every step."""

    def __init__(self, cfg: GymTaskConfig):
        self.variables = cfg.variables
        counts = [v["bins"] for v in self.variables]
        self._place = [math.prod(counts[i + 1 :]) for i in range(len(counts))]
        # per variable: (index, place, edges) or (index, place, low, n / (high - low), n - 1)
        self._plan = []
        for variable, place in zip(self.variables, self._place, strict=True):
            if "edges" in variable:
                self._plan.append((variable["index"], place, variable["edges"]))
            else:
                n, low, high = variable["bins"], variable["low"], variable["high"]
                self._plan.append((variable["index"], place, low, n / (high - low), n - 1))

    def __call__(self, observation: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Return the state index of each row of ``observation`` [n, dim] (or of one
        observation [dim]), written into ``out`` (int64 [n]) if given."""
        observation = np.asarray(observation, dtype=np.float64)
        if observation.ndim == 1:
            return self(observation[None, :])[0]
        state = np.zeros(len(observation), dtype=np.int64) if out is None else out
        for k, (index, place, *bins) in enumerate(self._plan):
            x = observation[:, index]
            if len(bins) == 1:  # edges: the number of edges <= x
                b = np.searchsorted(bins[0], x, side="right")
            else:  # uniform bins, clipped to the end bins
                low, scale, top = bins
                b = np.floor((x - low) * scale)
                np.clip(b, 0, top, out=b)
                b = b.astype(np.int64)
            if place != 1:
                b *= place
            if k == 0:
                np.copyto(state, b, casting="unsafe")
            else:
                state += b
        return state


def bin_of(variable: dict, x: np.ndarray) -> np.ndarray:
    """Return the bin [n] (int64) of the values ``x`` of one declared variable."""
    x = np.asarray(x, dtype=np.float64)
    if "edges" in variable:
        return np.searchsorted(variable["edges"], x, side="right").astype(np.int64)
    n, low, high = variable["bins"], variable["low"], variable["high"]
    index = np.floor((x - low) * (n / (high - low)))
    return np.clip(index, 0, n - 1).astype(np.int64)
