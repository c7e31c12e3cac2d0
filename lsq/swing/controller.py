"""A reference energy-pumping policy: the giant swing is possible with the discrete postures.

The rule looks only at the phase of the swing, i.e. the quadrant of (bar angle wrapped onto
[-pi, pi), sign of the bar velocity), and holds one posture per quadrant:

==============================  =========================  ===================
quadrant                        phase                      posture (shoulder, hip)
==============================  =========================  ===================
angle < 0, velocity >= 0        forward downswing          (+60, +45) arched
angle >= 0, velocity >= 0       forward upswing            (+60, -90) piked
angle >= 0, velocity < 0        backward downswing         (-60, +45) arched
angle < 0, velocity < 0         backward upswing           (+60, -90) piked
==============================  =========================  ===================

(The table above is ``HARD_PUMPING_POSTURES_DEG``, the reference of the domain before the
timestep study, ``giant_swing_hard``; the default domain has its own, ``PUMPING_POSTURES_DEG``
below.)  It is the gymnast's "tap": hang arched (legs behind) while falling, and whip the legs
forward into a pike as the body passes the bottom, which raises the centre of mass when
the swing is fastest and so pumps energy in (a pendulum shortened at the bottom and
lengthened at the ends gains energy each half swing).  The table was picked by
enumerating every one of the 9^4 quadrant tables on the default model (docs/giant_swing.md,
calibration); from rest it completes its first rotation after about 17 s and then keeps
rotating forward.  Postures are given in degrees and mapped to the nearest discrete action
of the config's target sets.
"""

from __future__ import annotations

import numpy as np

from lsq.metrics import wrap_angle
from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.domain import posture_targets

# (shoulder, hip) in degrees per quadrant index 2 * (velocity >= 0) + (angle >= 0).
# The table above, picked on the domain as it was (giant_swing_hard: implicitfast at 5 ms,
# 0.4 N m servos); under the converged physics (RK4) it no longer rotates.
HARD_PUMPING_POSTURES_DEG = (
    (60.0, -90.0),  # backward upswing
    (-60.0, 45.0),  # backward downswing
    (60.0, 45.0),  # forward downswing
    (60.0, -90.0),  # forward upswing
)
# The default domain's table (RK4 at 20 ms, 0.8 N m servos, damping 0.001 / 0): of the
# 9^4 tables, 108 rotate and keep rotating (>= 3 rotations in the last 10 of 30 s from
# rest; enumerate_quadrant_tables); this one first, after 6.4 s (docs/giant_swing.md):
# arched with the arms forward (shoulder -60, hip +45) on the backward swing, shoulder +60
# on the forward downswing, piked (hip -90) on the forward upswing.
PUMPING_POSTURES_DEG = (
    (-60.0, 45.0),  # backward upswing
    (-60.0, 45.0),  # backward downswing
    (60.0, 0.0),  # forward downswing
    (-60.0, -90.0),  # forward upswing
)
# The tables criterion 3 tries (lsq.studies.swing_calibration.controller_check), each picked by
# enumeration on one domain.
REFERENCE_TABLES = {"default": PUMPING_POSTURES_DEG, "hard": HARD_PUMPING_POSTURES_DEG}


class PumpingController:
    """Vectorised reference policy: ``act(bar_angle, bar_velocity)`` returns discrete actions."""

    def __init__(self, cfg: GiantSwingTaskConfig, postures_deg=PUMPING_POSTURES_DEG):
        targets = np.rad2deg(posture_targets(cfg))
        wanted = np.asarray(postures_deg, dtype=float)
        distance = np.abs(wanted[:, None, :] - targets[None, :, :]).sum(axis=2)
        self.quadrant_actions = distance.argmin(axis=1)

    def act(self, bar_angle, bar_velocity) -> np.ndarray:
        """Return the action index (int [n]) of each trial's swing quadrant."""
        quadrant = 2 * (np.asarray(bar_velocity) >= 0) + (wrap_angle(bar_angle) >= 0)
        return self.quadrant_actions[quadrant]


def enumerate_quadrant_tables(cfg: GiantSwingTaskConfig, *, seconds: float = 30.0, threads=1):
    """Run every quadrant table (one action per swing quadrant: n_actions ** 4 tables, each
    a trial of one lockstep engine) from rest for ``seconds``; return (tables [T, 4] of
    action indices, ordered as ``PumpingController.quadrant_actions``; the time (s) of
    each table's first full rotation, inf if none; its rotations in the last third).

    How the reference table was picked (docs/giant_swing.md): among the tables that keep
    rotating, the one that rotates first.
    """
    import itertools

    from lsq.metrics import EpisodeAccumulator
    from lsq.swing.engine import LockstepEngine

    steps = round(seconds / cfg.control_period)
    with LockstepEngine(cfg, 1) as probe:
        n_actions = probe.n_actions
    tables = np.array(list(itertools.product(range(n_actions), repeat=4)), dtype=np.int64)
    n = len(tables)
    rows = np.arange(n)
    first = np.full(n, np.inf)
    with LockstepEngine(cfg, n, threads=threads) as engine:
        engine.reset()
        acc = EpisodeAccumulator(n, n_actions, window=2, max_period=1)
        angle, velocity = np.zeros(n), np.zeros(n)
        at_two_thirds = np.zeros(n, dtype=np.int64)
        for t in range(steps):
            quadrant = 2 * (velocity >= 0) + (wrap_angle(angle) >= 0)
            actions = tables[rows, quadrant]
            out = engine.step(actions)
            acc.update(out.states, actions, out.rewards, out.bar_angle)
            angle, velocity = out.bar_angle.copy(), out.bar_velocity.copy()
            rotations = acc._forward + acc._backward
            first[(first == np.inf) & (rotations > 0)] = (t + 1) * cfg.control_period
            if t + 1 == steps - steps // 3:
                at_two_thirds = rotations.copy()
    return tables, first, rotations - at_two_thirds
