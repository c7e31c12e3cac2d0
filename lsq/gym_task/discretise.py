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
from bisect import bisect_right

import numpy as np

from lsq.gym_task.config import GymTaskConfig
from lsq.tabular import interval_bin

MANY_EDGES = 16  # more edges than this: a variable's bins by searchsorted


def n_states(cfg: GymTaskConfig) -> int:
    """Return the number of discrete states."""
    return math.prod(v["bins"] for v in cfg.variables)


class Discretiser:
    """Maps observations [n, dim] to state indices [n] (int64).

    The same bins as ``bin_of``'s, bit for bit, in a few whole-array operations (the
    engine calls it every step): ``state`` is the sum over variables of ``place * bin``,
    and an edges variable's ``bin(x)`` = k - (the number of edges e with x < e), the
    count ``searchsorted(..., side="right")`` gives, NaN and infinities included, so
    every edge of every variable is one column of a comparison ``x < e`` and
    ``state = sum(place * k) - (x < e) @ place``.  A uniform variable's bin is
    ``bin_of``'s own floor and clip, on all uniform variables at once.  The sums are of
    integers below ``MAX_STATES``, exact in float64.  (A variable of more than
    ``MANY_EDGES`` edges is searched instead: log k comparisons a value, not k.)"""

    def __init__(self, cfg: GymTaskConfig):
        self.variables = cfg.variables
        counts = [v["bins"] for v in self.variables]
        self._place = [math.prod(counts[i + 1 :]) for i in range(len(counts))]
        planned = list(zip(self.variables, self._place, strict=True))
        edges = [(v, p) for v, p in planned if "edges" in v and len(v["edges"]) <= MANY_EDGES]
        # a variable of many edges: searchsorted (log k a value, not k comparisons)
        self._searched = [(v, p) for v, p in planned if len(v.get("edges", ())) > MANY_EDGES]
        self._edge_column = np.array([v["index"] for v, _ in edges for _ in v["edges"]], int)
        self._edges = np.array([e for v, _ in edges for e in v["edges"]], dtype=np.float64)
        self._edge_place = np.array([p for v, p in edges for _ in v["edges"]], np.float64)
        self._base = sum(p * len(v["edges"]) for v, p in edges)
        uniform = [(v, p) for v, p in planned if "low" in v]
        self._column = np.array([v["index"] for v, _ in uniform], dtype=int)
        self._low = np.array([v["low"] for v, _ in uniform], dtype=np.float64)
        self._scale = np.array([v["bins"] / (v["high"] - v["low"]) for v, _ in uniform])
        self._top = np.array([v["bins"] - 1 for v, _ in uniform], dtype=np.float64)
        self._uniform_place = np.array([p for _, p in uniform], dtype=np.float64)
        # for ``few``, per variable: index, place, edges (floats) or None, low, scale, n - 1
        self._scalar_plan = [
            (v["index"], p, [float(e) for e in v["edges"]], 0.0, 0.0, 0)
            if "edges" in v
            else (v["index"], p, None, v["low"], v["bins"] / (v["high"] - v["low"]), v["bins"] - 1)
            for v, p in planned
        ]

    def few(self, observations: list[list[float]]) -> list[int]:
        """Return the state index of each of a few observations (lists of floats), by
        ``bisect`` and float arithmetic, no array operation (cheaper for a handful:
        the engine's resets): ``bin_of``'s bins bit for bit (the same comparisons, the
        same float64 floor), a NaN of a uniform variable aside (numpy's cast of it is
        undefined; bin 0 here)."""
        plan = self._scalar_plan
        states = []
        for x in observations:
            state = 0
            for index, place, edges, low, scale, top in plan:
                if edges is not None:
                    state += place * bisect_right(edges, x[index])
                else:
                    u = (x[index] - low) * scale
                    state += place * (0 if not u >= 0.0 else top if u >= top else int(u))
            states.append(state)
        return states

    def __call__(self, observation: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Return the state index of each row of ``observation`` [n, dim] (or of one
        observation [dim]), written into ``out`` (int64 [n]) if given."""
        observation = np.asarray(observation, dtype=np.float64)
        if observation.ndim == 1:
            return self(observation[None, :])[0]
        if len(self._edges):
            below = np.take(observation, self._edge_column, axis=1)
            np.less(below, self._edges, out=below)  # 1.0 where x < e
            count = np.dot(below, self._edge_place)
        else:
            count = np.zeros(len(observation))
        for variable, place in self._searched:
            x = observation[:, variable["index"]]
            count -= place * np.searchsorted(variable["edges"], x, side="right")
        if len(self._column):
            x = observation[:, self._column]
            bins = np.floor((x - self._low) * self._scale)
            np.clip(bins, 0, self._top, out=bins)
            count -= np.dot(bins, self._uniform_place)
        # state = base - count
        if out is None:
            return (self._base - count).astype(np.int64)
        np.subtract(self._base, count, out=out, casting="unsafe")
        return out


def bin_of(variable: dict, x: np.ndarray) -> np.ndarray:
    """Return the bin [n] (int64) of the values ``x`` of one declared variable."""
    x = np.asarray(x, dtype=np.float64)
    if "edges" in variable:
        return np.searchsorted(variable["edges"], x, side="right").astype(np.int64)
    return interval_bin(x, variable["low"], variable["high"], variable["bins"])
