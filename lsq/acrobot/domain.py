"""dm_control's acrobot, as shipped: its model, its environment and its reward, vectorised.

Nothing of the physics is ours: ``get_model_and_assets`` is
``dm_control.suite.acrobot.get_model_and_assets`` (the suite's MJCF, read from the
installed package), and ``load`` is ``dm_control.suite.load("acrobot", task)``.  The
suite's angles: q_shoulder = 0 with the upper arm pointing up (hanging is pi), q_elbow
the lower arm relative to the upper one; both hinges turn about the y axis.

Reward (``Balance._get_reward`` of the suite): with d the distance from the ``tip``
site to the ``target`` site and r the target's radius (0.2 m),
``rewards.tolerance(d, bounds=(0, r), margin=m)``, m = 1 for ``swingup`` (1 inside,
exp(-(d - r)^2 ln(10)) outside: the gaussian sigmoid with value 0.1 at the margin) and
m = 0 for ``swingup_sparse`` (1 inside, 0 outside).  ``tip_distance`` computes d from
the joint angles by the chain's kinematics: with l_1 the lower arm's offset in the
upper arm, l_2 the tip's in the lower arm and h the shoulder's height, the tip is at
x = l_1 sin q_1 + l_2 sin(q_1 + q_2), z = h + l_1 cos q_1 + l_2 cos(q_1 + q_2).
"""

from __future__ import annotations

import numpy as np
from dm_control import suite
from dm_control.suite import acrobot
from dm_control.utils import rewards

from lsq.acrobot.config import AcrobotTaskConfig

get_model_and_assets = acrobot.get_model_and_assets
JOINTS = ("shoulder", "elbow")
# The suite's Balance._get_reward: margin=0 if sparse else 1 (dm_control/suite/acrobot.py).
MARGINS = {"swingup": 1.0, "swingup_sparse": 0.0}
HANGING = (np.pi, 0.0)  # (q_shoulder, q_elbow) hanging straight down


def load(cfg: AcrobotTaskConfig | None = None, random=None):
    """Return the suite's own ``acrobot`` environment of ``cfg.suite_task`` (its 10-s,
    1000-step episodes and its random initial state)."""
    cfg = cfg or AcrobotTaskConfig()
    return suite.load("acrobot", cfg.suite_task, task_kwargs={"random": random})


class Geometry:
    """The lengths of the suite's model that the reward needs, read from the model."""

    def __init__(self, model):
        self.shoulder_height = float(model.body("upper_arm").pos[2])
        self.upper = float(model.body("lower_arm").pos[2])
        self.lower = float(model.site("tip").pos[2])
        self.target = np.asarray(model.site("target").pos, dtype=float).copy()
        self.target_radius = float(model.site("target").size[0])

    def tip_distance(self, shoulder, elbow) -> np.ndarray:
        """Return the distance from the tip to the target for each (q_shoulder, q_elbow)."""
        shoulder = np.asarray(shoulder, dtype=float)
        total = shoulder + np.asarray(elbow, dtype=float)
        x = self.upper * np.sin(shoulder) + self.lower * np.sin(total)
        z = self.shoulder_height + self.upper * np.cos(shoulder) + self.lower * np.cos(total)
        dx, dz = self.target[0] - x, self.target[2] - z
        return np.sqrt(dx * dx + self.target[1] ** 2 + dz * dz)

    def reward(self, cfg: AcrobotTaskConfig, distance) -> np.ndarray:
        """Return the suite task's reward for each tip-to-target distance."""
        margin = MARGINS[cfg.suite_task]
        return rewards.tolerance(
            np.asarray(distance, dtype=float), bounds=(0, self.target_radius), margin=margin
        )


def initial_positions(cfg: AcrobotTaskConfig, rngs) -> np.ndarray | None:
    """Return each trial's initial (q_shoulder, q_elbow) [n, 2] for ``initial_state=random``
    (the suite's uniform [-pi, pi), one draw of two per trial from its generator in
    ``rngs``), or None (hanging still: the engine's default)."""
    if cfg.initial_state == "hanging":
        return None
    return np.stack([rng.uniform(-np.pi, np.pi, 2) for rng in rngs])
