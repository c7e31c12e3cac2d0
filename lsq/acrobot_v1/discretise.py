"""Acrobot-v1's tabular state: uniform bins of all four state variables over their ranges.

The variables and their ranges: theta1 and theta2 on [-pi, pi) (gymnasium wraps both onto
[-pi, pi]; pi itself falls in the last bin), dtheta1 on [-4 pi, 4 pi] and dtheta2 on
[-9 pi, 9 pi] (gymnasium clips them there; each bound falls in its end bin).  For ``n``
bins of [low, high], ``bin(x) = min(floor((x - low) n / (high - low)), n - 1)``, and with
``n_1 .. n_4`` the four ``task.*_bins``::

    state = ((bin_1 * n_2 + bin_2) * n_3 + bin_3) * n_4 + bin_4

By default 6 bins each, 6^4 = 1296 states: one tiling of the 6 x 6 x 6 x 6 grid that
Sutton (1996) tile-codes the acrobot with (48 tilings there; here one, so a table).
docs/acrobot_v1.md says why.
"""

from __future__ import annotations

import numpy as np

from lsq.acrobot_v1.config import AcrobotV1TaskConfig
from lsq.acrobot_v1.dynamics import MAX_VEL_1, MAX_VEL_2

# (low, high) of theta1, theta2, dtheta1, dtheta2.
RANGES = ((-np.pi, np.pi), (-np.pi, np.pi), (-MAX_VEL_1, MAX_VEL_1), (-MAX_VEL_2, MAX_VEL_2))


def bins(cfg: AcrobotV1TaskConfig) -> tuple[int, int, int, int]:
    """Return the bins of theta1, theta2, dtheta1, dtheta2."""
    return (cfg.theta1_bins, cfg.theta2_bins, cfg.dtheta1_bins, cfg.dtheta2_bins)


def n_states(cfg: AcrobotV1TaskConfig) -> int:
    """Return the number of discrete states."""
    return int(np.prod(bins(cfg)))


def n_actions(cfg: AcrobotV1TaskConfig) -> int:
    """Return the number of discrete torques."""
    return len(cfg.torques)


class Discretiser:
    """Maps states [4, n] (rows theta1, theta2, dtheta1, dtheta2) to state indices [n].

    Precomputes each variable's offset, scale, last bin and place value, so one call is
    a few operations on the [4, n] array.
    """

    def __init__(self, cfg: AcrobotV1TaskConfig):
        counts = np.asarray(bins(cfg), dtype=np.int64)
        low = np.array([r[0] for r in RANGES])
        high = np.array([r[1] for r in RANGES])
        self._columns = (low, counts / (high - low), (counts - 1).astype(float))
        self._full: dict[int, tuple[np.ndarray, ...]] = {}
        # place values n_2 n_3 n_4, n_3 n_4, n_4, 1 (float: the dot product of small whole
        # numbers is exact)
        self._place = np.append(np.cumprod(counts[::-1])[::-1][1:], 1).astype(float)

    def _constants(self, n: int) -> tuple[np.ndarray, ...]:
        # low, scale, last bin as [4, n] arrays: same-shape operands are numpy's fast path
        if n not in self._full:
            self._full[n] = tuple(np.repeat(c[:, None], n, axis=1) for c in self._columns)
        return self._full[n]

    def __call__(self, y: np.ndarray, out: np.ndarray | None = None, scratch=None) -> np.ndarray:
        """Return the state index of each column of ``y`` [4, n] (or of one state [4]),
        written into ``out`` (int64 [n]) if given; ``scratch`` (float [4, n]) spares an
        allocation."""
        y = np.asarray(y, dtype=float)
        if y.ndim == 1:
            return self(y[:, None])[0]
        low, scale, last = self._constants(y.shape[1])
        index = np.subtract(y, low, out=scratch)
        np.multiply(index, scale, out=index)
        np.floor(index, out=index)
        np.maximum(index, 0.0, out=index)
        np.minimum(index, last, out=index)
        state = self._place @ index
        if out is None:
            return state.astype(np.int64)
        np.copyto(out, state, casting="unsafe")
        return out


def discretise(cfg: AcrobotV1TaskConfig, y) -> np.ndarray:
    """Return the state index of each column of ``y`` [4, n] (see ``Discretiser``)."""
    return Discretiser(cfg)(y)
