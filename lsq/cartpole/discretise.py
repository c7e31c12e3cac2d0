"""The cartpole's tabular state: uniform bins of the pole angle and of the cart position, and
the signs of both velocities.

The pole angle is measured from hanging, a = wrap(q - pi) on [-pi, pi) (the suite's q is
0 pointing up); for ``n`` angle bins, ``bin(a) = min(floor((a + pi) / (2 pi) n), n - 1)``,
so bin 0 starts at the top (-pi) and the upright pole lies on the edge between bins
n - 1 and 0 (which side it leans to).  The cart position x gets ``p`` uniform bins of the
rail, the slider's range [-1.8, 1.8] m (``config.SLIDER_RANGE``); the soft end stops let
the cart press a little past them, into the outer bins.  With ``v`` = 2 velocity classes
per coordinate (1 for a non-negative rate, 0 for a negative one; 1 class without
``velocity_sign``)::

    state = ((bin_a * p + bin_x) * v + class_cart) * v + class_pole
"""

from __future__ import annotations

import numpy as np

from lsq.cartpole.config import SLIDER_RANGE, CartpoleTaskConfig


def n_actions(cfg: CartpoleTaskConfig) -> int:
    """Return the number of discrete forces."""
    return len(cfg.forces)


def n_velocity_classes(cfg: CartpoleTaskConfig) -> int:
    """Return 2 when the velocities' signs are part of the state, else 1."""
    return 2 if cfg.velocity_sign else 1


def n_states(cfg: CartpoleTaskConfig) -> int:
    """Return the number of discrete states."""
    return cfg.angle_bins * cfg.position_bins * n_velocity_classes(cfg) ** 2


def hinge_bin(hinge, bins: int) -> np.ndarray:
    """Return the bin in 0 .. bins - 1 of each pole angle from hanging, wrap(q - pi), from
    the suite's hinge angle q: (wrap(q - pi) + pi) is q mod 2 pi."""
    index = np.floor(np.mod(np.asarray(hinge, dtype=float), 2 * np.pi) * (bins / (2 * np.pi)))
    return np.minimum(index, bins - 1).astype(np.int64)  # can round up to bins


def position_bin(position, bins: int) -> np.ndarray:
    """Return the bin in 0 .. bins - 1 of each cart position (m), clipped to the rail."""
    low, high = SLIDER_RANGE
    index = np.floor((np.asarray(position, dtype=float) - low) * (bins / (high - low)))
    return np.maximum(np.minimum(index, bins - 1), 0).astype(np.int64)


def discretise(cfg: CartpoleTaskConfig, cart, hinge, cart_rate, hinge_rate) -> np.ndarray:
    """Return the state index of each trial from the suite's qpos (x, q) and qvel."""
    state = hinge_bin(hinge, cfg.angle_bins) * cfg.position_bins
    state = state + position_bin(cart, cfg.position_bins)
    if cfg.velocity_sign:
        state = state * 2 + (np.asarray(cart_rate) >= 0)
        state = state * 2 + (np.asarray(hinge_rate) >= 0)
    return state
