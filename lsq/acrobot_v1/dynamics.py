"""Gymnasium's Acrobot-v1 step, vectorised over trials: RK4 over [0, dt], wrap, clip.

The source is ``gymnasium/envs/classic_control/acrobot.py`` (gymnasium 1.4.0, pinned in
requirements.in): ``AcrobotEnv._dsdt`` with ``book_or_nips = "book"``, ``rk4`` over
``t = [0, dt]`` with dt = 0.2 s, then ``wrap`` of both angles onto [-pi, pi] and
``bound`` of the velocities to +-4 pi and +-9 pi; no torque noise
(``torque_noise_max = 0``).  The state is (theta1, theta2, dtheta1, dtheta2): theta1 the
first link's angle from hanging straight down, theta2 the second's relative to the first.

Bit for bit: every arithmetic operation is gymnasium's, in gymnasium's order, on float64
(IEEE operations give the same bits on a [n] array as on one numpy scalar), with two
exceptions that would not: ``x**2`` of an array is numpy's ``x * x`` while gymnasium's
``np.float64 ** 2`` calls the C library's ``pow``, which differs from ``x * x`` in the
last bit for about one value in a thousand; ``np.float_power(x, 2.0)`` calls that same
``pow`` elementwise (``square``).  And gymnasium's ``wrap`` loops (``while x > M: x -=
M - m``), so ``wrap`` here subtracts 2 pi from the rows still above pi until none is, not
``np.mod``.  ``tests/test_acrobot_v1.py`` checks states, rewards and terminations
against ``gymnasium.make("Acrobot-v1")`` bitwise.

Every array is [4, n] (one row per state variable) or [n]; ``Integrator`` preallocates
its buffers, so a step allocates only numpy's temporaries of the derivative.
"""

from __future__ import annotations

import numpy as np
from numpy import pi

# AcrobotEnv's class constants.
DT = 0.2  # s, the integration step and the control step
LINK_LENGTH_1 = 1.0  # m
LINK_MASS_1 = 1.0  # kg
LINK_MASS_2 = 1.0  # kg
LINK_COM_POS_1 = 0.5  # m, centre of mass of link 1 from the shoulder
LINK_COM_POS_2 = 0.5  # m, centre of mass of link 2 from the elbow
LINK_MOI = 1.0  # kg m^2, both links' moments of inertia
GRAVITY = 9.8  # m s^-2 (_dsdt's g)
MAX_VEL_1 = 4 * pi  # rad/s
MAX_VEL_2 = 9 * pi  # rad/s
# The goal: the tip above the shoulder by more than one link length, -cos(t1) - cos(t1 + t2) > 1.
GOAL_HEIGHT = 1.0


def square(x: np.ndarray) -> np.ndarray:
    """Return ``x ** 2`` as gymnasium's numpy scalars compute it (the C library's pow)."""
    return np.float_power(x, 2.0)


def derivatives(y: np.ndarray, torque: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Write d/dt (theta1, theta2, dtheta1, dtheta2) at ``y`` [4, n] under ``torque`` [n]
    into ``out`` [4, n] (``AcrobotEnv._dsdt``, the book's equations, term by term)."""
    m1, m2 = LINK_MASS_1, LINK_MASS_2
    l1 = LINK_LENGTH_1
    lc1, lc2 = LINK_COM_POS_1, LINK_COM_POS_2
    I1 = I2 = LINK_MOI  # noqa: N806 (gymnasium's names)
    g = GRAVITY
    a = torque
    theta1, theta2, dtheta1, dtheta2 = y
    cos_theta2 = np.cos(theta2)
    sin_theta2 = np.sin(theta2)
    d1 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * cos_theta2) + I1 + I2
    d2 = m2 * (lc2**2 + l1 * lc2 * cos_theta2) + I2
    phi2 = m2 * lc2 * g * np.cos(theta1 + theta2 - pi / 2.0)
    phi1 = (
        -m2 * l1 * lc2 * square(dtheta2) * sin_theta2
        - 2 * m2 * l1 * lc2 * dtheta2 * dtheta1 * sin_theta2
        + (m1 * lc1 + m2 * l1) * g * np.cos(theta1 - pi / 2)
        + phi2
    )
    ddtheta2 = (a + d2 / d1 * phi1 - m2 * l1 * lc2 * square(dtheta1) * sin_theta2 - phi2) / (
        m2 * lc2**2 + I2 - square(d2) / d1
    )
    ddtheta1 = -(d2 * ddtheta2 + phi1) / d1
    out[0] = dtheta1
    out[1] = dtheta2
    out[2] = ddtheta1
    out[3] = ddtheta2
    return out


class Integrator:
    """One control step of ``n`` trials: gymnasium's ``rk4`` over [0, DT], then wrap and clip.

    ``integrate(y, torque)`` writes the RK4 result from ``y`` [4, n] into ``raw`` (the
    caller checks it for divergence: the wrap would loop forever on an infinite angle);
    ``settle(y)`` copies ``raw`` into ``y``, wraps both angles and clips both velocities,
    and returns the whole turns (int64 [n]) the wrap took off theta1, so the caller can
    keep theta1 unwrapped.
    """

    def __init__(self, n: int):
        self.n = n
        self.k = np.empty((4, 4, n))  # k1 .. k4
        self.point = np.empty((4, n))  # where the next derivative is taken
        self.raw = np.empty((4, n))
        self._mask = np.empty(n, dtype=bool)

    def integrate(self, y: np.ndarray, torque: np.ndarray) -> np.ndarray:
        """Write ``rk4(_dsdt, (y, torque), [0, DT])`` into ``raw`` [4, n]; return it."""
        k1, k2, k3, k4 = self.k
        point = self.point
        # rk4(derivs, y0, [0, dt]): dt = t[1] - t[0] = 0.2 - 0, dt2 = dt / 2.0.
        dt = DT - 0
        dt2 = dt / 2.0
        derivatives(y, torque, k1)
        np.add(y, dt2 * k1, out=point)
        derivatives(point, torque, k2)
        np.add(y, dt2 * k2, out=point)
        derivatives(point, torque, k3)
        np.add(y, dt * k3, out=point)
        derivatives(point, torque, k4)
        np.add(y, dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4), out=self.raw)
        return self.raw

    def settle(self, y: np.ndarray) -> np.ndarray:
        """Set ``y`` [4, n] to ``raw`` wrapped and clipped (AcrobotEnv.step); return the
        turns the wrap took off theta1 (int64 [n])."""
        np.copyto(y, self.raw)
        turns = wrap(y[0], self._mask)
        wrap(y[1], self._mask)
        bound(y[2], MAX_VEL_1)
        bound(y[3], MAX_VEL_2)
        return turns


def wrap(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Wrap ``x`` [n] onto [-pi, pi] in place as gymnasium's ``wrap(x, -pi, pi)`` does
    (subtract, then add, 2 pi while outside); return the turns taken off (int64 [n])."""
    low, high = -pi, pi
    diff = high - low
    turns = np.zeros(x.shape, dtype=np.int64)
    while np.greater(x, high, out=mask).any():
        np.subtract(x, diff, out=x, where=mask)
        turns += mask
    while np.less(x, low, out=mask).any():
        np.add(x, diff, out=x, where=mask)
        turns -= mask
    return turns


def bound(x: np.ndarray, limit: float) -> None:
    """Clip ``x`` [n] to [-limit, limit] in place (gymnasium's ``bound``: min(max(x, m), M))."""
    np.maximum(x, -limit, out=x)
    np.minimum(x, limit, out=x)


def terminal(y: np.ndarray) -> np.ndarray:
    """Return whether each state of ``y`` [4, n] is the goal (``AcrobotEnv._terminal``)."""
    return -np.cos(y[0]) - np.cos(y[1] + y[0]) > GOAL_HEIGHT
