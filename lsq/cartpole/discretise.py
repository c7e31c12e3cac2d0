"""The cartpole's tabular state: uniform bins of the pole angle and of the cart position, and
the signs of both velocities.

The pole angle is measured from hanging, a = wrap(q - pi) on [-pi, pi) (the suite's q is
0 pointing up); for ``n`` angle bins, ``bin(a) = min(floor((a + pi) / (2 pi) n), n - 1)``,
so bin 0 starts at the top (-pi) and the upright pole lies on the edge between bins
n - 1 and 0 (which side it leans to).  The cart position x gets ``p`` uniform bins of the
rail, the slider's range [-1.8, 1.8] m (``config.SLIDER_RANGE``); the soft end stops let
the cart press a little past them, into the outer bins.  With ``v`` = 2 velocity classes
per coordinate (1 for a non-negative rate, 0 for a negative one; 1 class without
``velocity_sign``), on the uniform grid of ``lsq.tabular``::

    state = ((bin_a * p + bin_x) * v + class_cart) * v + class_pole
"""

from __future__ import annotations

import numpy as np

from lsq.cartpole.config import SLIDER_RANGE, CartpoleTaskConfig
from lsq.tabular import cyclic_bin, grid_size, grid_state, interval_bin


def n_actions(cfg: CartpoleTaskConfig) -> int:
    """Return the number of discrete forces."""
    return len(cfg.forces)


def n_states(cfg: CartpoleTaskConfig) -> int:
    """Return the number of discrete states."""
    return grid_size((cfg.angle_bins, cfg.position_bins), 2, cfg.velocity_sign)


def hinge_bin(hinge, bins: int) -> np.ndarray:
    """Return the bin in 0 .. bins - 1 of each pole angle from hanging, wrap(q - pi), from
    the suite's hinge angle q: (wrap(q - pi) + pi) is q mod 2 pi."""
    return cyclic_bin(hinge, bins)


def position_bin(position, bins: int) -> np.ndarray:
    """Return the bin in 0 .. bins - 1 of each cart position (m), clipped to the rail."""
    return interval_bin(position, *SLIDER_RANGE, bins)


def discretise(cfg: CartpoleTaskConfig, cart, hinge, cart_rate, hinge_rate) -> np.ndarray:
    """Return the state index of each trial from the suite's qpos (x, q) and qvel."""
    counts = (cfg.angle_bins, cfg.position_bins)
    bins = (hinge_bin(hinge, counts[0]), position_bin(cart, counts[1]))
    return grid_state(bins, counts, (cart_rate, hinge_rate), cfg.velocity_sign)
