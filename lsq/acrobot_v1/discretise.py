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
from lsq.tabular import UniformGrid, grid_size

# (low, high) of theta1, theta2, dtheta1, dtheta2.
RANGES = ((-np.pi, np.pi), (-np.pi, np.pi), (-MAX_VEL_1, MAX_VEL_1), (-MAX_VEL_2, MAX_VEL_2))


def bins(cfg: AcrobotV1TaskConfig) -> tuple[int, int, int, int]:
    """Return the bins of theta1, theta2, dtheta1, dtheta2."""
    return (cfg.theta1_bins, cfg.theta2_bins, cfg.dtheta1_bins, cfg.dtheta2_bins)


def n_states(cfg: AcrobotV1TaskConfig) -> int:
    """Return the number of discrete states."""
    return grid_size(bins(cfg))


def n_actions(cfg: AcrobotV1TaskConfig) -> int:
    """Return the number of discrete torques."""
    return len(cfg.torques)


class Discretiser(UniformGrid):
    """Maps states [4, n] (rows theta1, theta2, dtheta1, dtheta2) to state indices [n]:
    ``lsq.tabular.UniformGrid`` on ``RANGES`` with the config's bins."""

    def __init__(self, cfg: AcrobotV1TaskConfig):
        super().__init__(RANGES, bins(cfg))


def discretise(cfg: AcrobotV1TaskConfig, y) -> np.ndarray:
    """Return the state index of each column of ``y`` [4, n] (see ``Discretiser``)."""
    return Discretiser(cfg)(y)
