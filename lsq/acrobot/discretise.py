"""The acrobot's tabular state: uniform bins of both angles and the signs of both velocities.

Angles are measured from hanging straight down: a = wrap(q_shoulder - pi) for the
upper arm (the suite's q_shoulder is 0 pointing up) and e = wrap(q_elbow) for the
elbow, each wrapped onto [-pi, pi).  For ``n`` bins, ``bin(x) = min(floor((x + pi) /
(2 pi) n), n - 1)``: bin 0 starts at the top (-pi).  With ``v`` = 2 velocity classes
per joint (1 for a non-negative rate, 0 for a negative one; 1 class without
``velocity_sign``)::

    state = ((bin_a * n_e + bin_e) * v + class_shoulder) * v + class_elbow
"""

from __future__ import annotations

import numpy as np

from lsq.acrobot.config import AcrobotTaskConfig


def n_actions(cfg: AcrobotTaskConfig) -> int:
    """Return the number of discrete torques."""
    return len(cfg.torques)


def n_velocity_classes(cfg: AcrobotTaskConfig) -> int:
    """Return 2 when the velocities' signs are part of the state, else 1."""
    return 2 if cfg.velocity_sign else 1


def n_states(cfg: AcrobotTaskConfig) -> int:
    """Return the number of discrete states."""
    return cfg.shoulder_bins * cfg.elbow_bins * n_velocity_classes(cfg) ** 2


def angle_bin(angle, bins: int) -> np.ndarray:
    """Return the bin in 0 .. bins - 1 of each angle (measured from hanging, unwrapped)."""
    turned = np.mod(np.asarray(angle, dtype=float) + np.pi, 2 * np.pi)
    index = np.floor(turned * (bins / (2 * np.pi)))
    return np.minimum(index, bins - 1).astype(np.int64)  # can round up to bins


def discretise(cfg: AcrobotTaskConfig, shoulder, elbow, shoulder_rate, elbow_rate) -> np.ndarray:
    """Return the state index of each trial from the suite's joint angles (qpos) and rates."""
    state = angle_bin(np.asarray(shoulder) - np.pi, cfg.shoulder_bins) * cfg.elbow_bins
    state = state + angle_bin(elbow, cfg.elbow_bins)
    if cfg.velocity_sign:
        state = state * 2 + (np.asarray(shoulder_rate) >= 0)
        state = state * 2 + (np.asarray(elbow_rate) >= 0)
    return state
