"""The acrobot's tabular state: uniform bins of both angles and the signs of both velocities.

Angles are measured from hanging straight down: a = wrap(q_shoulder - pi) for the
upper arm (the suite's q_shoulder is 0 pointing up) and e = wrap(q_elbow) for the
elbow, each wrapped onto [-pi, pi).  For ``n`` bins, ``bin(x) = min(floor((x + pi) /
(2 pi) n), n - 1)``: bin 0 starts at the top (-pi).  With ``v`` = 2 velocity classes
per joint (1 for a non-negative rate, 0 for a negative one; 1 class without
``velocity_sign``), on the uniform grid of ``lsq.tabular``::

    state = ((bin_a * n_e + bin_e) * v + class_shoulder) * v + class_elbow
"""

from __future__ import annotations

import numpy as np

from lsq.acrobot.config import AcrobotTaskConfig
from lsq.tabular import angle_bin, grid_size, grid_state


def n_actions(cfg: AcrobotTaskConfig) -> int:
    """Return the number of discrete torques."""
    return len(cfg.torques)


def n_states(cfg: AcrobotTaskConfig) -> int:
    """Return the number of discrete states."""
    return grid_size((cfg.shoulder_bins, cfg.elbow_bins), 2, cfg.velocity_sign)


def discretise(cfg: AcrobotTaskConfig, shoulder, elbow, shoulder_rate, elbow_rate) -> np.ndarray:
    """Return the state index of each trial from the suite's joint angles (qpos) and rates."""
    counts = (cfg.shoulder_bins, cfg.elbow_bins)
    bins = (angle_bin(np.asarray(shoulder) - np.pi, counts[0]), angle_bin(elbow, counts[1]))
    return grid_state(bins, counts, (shoulder_rate, elbow_rate), cfg.velocity_sign)
