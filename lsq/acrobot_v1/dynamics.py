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

Every array is [4, n] (one row per state variable) or [n].  ``derivatives`` is
``_dsdt`` written as gymnasium writes it; ``Derivatives`` computes the same bits into
preallocated buffers (the engine's inner loop allocates nothing), and ``Integrator``
steps with it.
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
TWO_PI = pi - (-pi)  # wrap's M - m: one turn
# The goal: the tip above the shoulder by more than one link length, -cos(t1) - cos(t1 + t2) > 1.
GOAL_HEIGHT = 1.0


def square(x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Return ``x ** 2`` as gymnasium's numpy scalars compute it (the C library's pow)."""
    return np.float_power(x, 2.0, out=out)


def derivatives(y: np.ndarray, torque: np.ndarray) -> np.ndarray:
    """Return d/dt (theta1, theta2, dtheta1, dtheta2) [4, n] at ``y`` [4, n] under
    ``torque`` [n]: ``AcrobotEnv._dsdt`` with the book's equations, term by term, for
    reading (``Derivatives`` computes the same bits without temporaries)."""
    m1, m2 = LINK_MASS_1, LINK_MASS_2
    l1 = LINK_LENGTH_1
    lc1, lc2 = LINK_COM_POS_1, LINK_COM_POS_2
    I1 = I2 = LINK_MOI  # noqa: N806 (gymnasium's names)
    g = GRAVITY
    a = torque
    theta1, theta2, dtheta1, dtheta2 = y
    d1 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * np.cos(theta2)) + I1 + I2
    d2 = m2 * (lc2**2 + l1 * lc2 * np.cos(theta2)) + I2
    phi2 = m2 * lc2 * g * np.cos(theta1 + theta2 - pi / 2.0)
    phi1 = (
        -m2 * l1 * lc2 * square(dtheta2) * np.sin(theta2)
        - 2 * m2 * l1 * lc2 * dtheta2 * dtheta1 * np.sin(theta2)
        + (m1 * lc1 + m2 * l1) * g * np.cos(theta1 - pi / 2)
        + phi2
    )
    ddtheta2 = (a + d2 / d1 * phi1 - m2 * l1 * lc2 * square(dtheta1) * np.sin(theta2) - phi2) / (
        m2 * lc2**2 + I2 - square(d2) / d1
    )
    ddtheta1 = -(d2 * ddtheta2 + phi1) / d1
    return np.stack([dtheta1, dtheta2, ddtheta1, ddtheta2])


def _constants() -> dict[str, float]:
    """Return the constant factors and terms of ``derivatives``, folded as Python folds
    them (left to right, before they meet an array)."""
    m1, m2 = LINK_MASS_1, LINK_MASS_2
    l1 = LINK_LENGTH_1
    lc1, lc2 = LINK_COM_POS_1, LINK_COM_POS_2
    I1 = I2 = LINK_MOI  # noqa: N806
    g = GRAVITY
    return {
        "d1_base": m1 * lc1**2,  # d1 = base + m2 * (inner + cos_scale * cos t2) + I1 + I2
        "d1_inner": l1**2 + lc2**2,
        "d1_cos": 2 * l1 * lc2,
        "m2": m2,
        "I1": I1,
        "I2": I2,
        "d2_inner": lc2**2,  # d2 = m2 * (inner + cos_scale * cos t2) + I2
        "d2_cos": l1 * lc2,
        "phi2": m2 * lc2 * g,  # phi2 = this * cos(t1 + t2 - pi / 2)
        "phi1_v2v2": -m2 * l1 * lc2,  # times dtheta2**2 sin t2
        "phi1_v2v1": 2 * m2 * l1 * lc2,  # times dtheta2, dtheta1, sin t2 (in that order)
        "phi1_cos": (m1 * lc1 + m2 * l1) * g,  # times cos(t1 - pi / 2)
        "dd2_v1v1": m2 * l1 * lc2,  # times dtheta1**2 sin t2
        "dd2_den": m2 * lc2**2 + I2,  # the denominator's constant
    }


def _scalar(value: float) -> np.ndarray:
    """Return ``value`` as a 0-d float64 array: the same operand as the Python float, at
    about half the cost per numpy call (no conversion each time)."""
    return np.array(value, dtype=np.float64)


class _Views:
    """The row views that ``Derivatives`` takes of a few [4, n] arrays, made once each (a
    view costs about a fifth of a numpy call)."""

    def __init__(self):
        self._made: list[tuple[np.ndarray, tuple]] = []

    def __call__(self, y: np.ndarray) -> tuple:
        """Return (y[0], y[1], y[2], y[3], y[:2], y[2:]) of ``y``."""
        for array, views in self._made:
            if array is y:
                return views
        views = (*y, y[:2], y[2:])
        self._made = [*self._made[-3:], (y, views)]
        return views


class Derivatives:
    """``derivatives`` for ``n`` trials into preallocated buffers, bit for bit.

    The same operations on the same operands in the same order, except where IEEE
    arithmetic makes a change exact: x + y and x * y are y + x and y * x; constant
    factors are folded as Python folds them (``_constants``); a factor of 1 is dropped
    (1 * x is x); t - 0.0 is t.  Rows that take the same operation share one call where
    no broadcasting is needed (numpy's fast path: same-shape contiguous operands): the
    three cosines, the two cosine factors, the three velocity products.  Constants are
    arrays (a Python float costs a conversion in every call).  The cost of a step of 50
    trials is the number of numpy calls, not the arithmetic: here 34 per derivative.
    """

    def __init__(self, n: int):
        c = _constants()
        for key in ("m2", "d1_cos", "phi1_v2v1"):
            if c[key] != 1.0:  # their multiplication is dropped: exact only for 1
                raise NotImplementedError(f"Derivatives assumes {key} = 1, got {c[key]}")
        self.c = {k: np.array(v, dtype=np.float64) for k, v in c.items()}
        rows = lambda *values: np.repeat(np.array(values)[:, None], n, axis=1)  # noqa: E731
        # trig rows: (t1 + t2) - pi / 2, t1 - pi / 2, t2, and their cosines
        self.trig = np.empty((3, n))
        self.half_pi = np.array(pi / 2.0)  # == pi / 2
        self.shift = rows(pi / 2, 0.0)  # (t1, t2) - this
        self.cos_factors = rows(c["phi2"], c["phi1_cos"])
        # velocity products dtheta1**2, dtheta2**2, dtheta2 * dtheta1, times their factors
        # and sin t2: the terms of ddtheta2 and phi1
        self.products = np.empty((3, n))
        self.product_factors = rows(c["dd2_v1v1"], c["phi1_v2v2"], c["phi1_v2v1"])
        self.sin2, self.d1, self.d2, self.square_d2, self.ratio, self.phi1 = np.empty((6, n))
        self.views = _Views()

    def __call__(self, y: np.ndarray, torque: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Write the derivatives at ``y`` [4, n] under ``torque`` [n] into ``out`` [4, n]."""
        add, sub, mul, div = np.add, np.subtract, np.multiply, np.divide
        c, trig, products = self.c, self.trig, self.products
        sin2, d1, d2, square_d2, ratio, phi1 = (
            self.sin2, self.d1, self.d2, self.square_d2, self.ratio, self.phi1,
        )  # fmt: skip
        theta1, theta2, dtheta1, dtheta2, angles, velocities = self.views(y)
        _, _, ddtheta1, ddtheta2, rates, _ = self.views(out)
        # cos(t1 + t2 - pi / 2.0), cos(t1 - pi / 2), cos t2; sin t2
        add(theta1, theta2, out=trig[0])
        sub(trig[0], self.half_pi, out=trig[0])
        sub(angles, self.shift, out=trig[1:])
        np.cos(trig, out=trig)
        cos2 = trig[2]
        np.sin(theta2, out=sin2)
        # phi2 = phi2 cos(t1 + t2 - pi / 2.0); phi1_cos cos(t1 - pi / 2), in place
        mul(trig[:2], self.cos_factors, out=trig[:2])
        phi2, gravity1 = trig[0], trig[1]
        # d1 = d1_base + m2 * (d1_inner + d1_cos cos t2) + I1 + I2 (m2 = d1_cos = 1)
        add(cos2, c["d1_inner"], out=d1)
        add(d1, c["d1_base"], out=d1)
        add(d1, c["I1"], out=d1)
        add(d1, c["I2"], out=d1)
        # d2 = m2 * (d2_inner + d2_cos cos t2) + I2
        mul(cos2, c["d2_cos"], out=d2)
        add(d2, c["d2_inner"], out=d2)
        add(d2, c["I2"], out=d2)
        # dd2_v1v1 dtheta1**2 sin t2, phi1_v2v2 dtheta2**2 sin t2, dtheta2 dtheta1 sin t2
        square(velocities, out=products[:2])
        mul(dtheta2, dtheta1, out=products[2])
        mul(products, self.product_factors, out=products)
        mul(products, sin2, out=products)
        # phi1 = phi1_v2v2 ... - phi1_v2v1 ... + phi1_cos cos(t1 - pi / 2) + phi2
        sub(products[1], products[2], out=phi1)
        add(phi1, gravity1, out=phi1)
        add(phi1, phi2, out=phi1)
        # ddtheta2 = (a + d2 / d1 phi1 - dd2_v1v1 ... - phi2) / (dd2_den - d2**2 / d1)
        div(d2, d1, out=ddtheta2)
        mul(ddtheta2, phi1, out=ddtheta2)
        add(ddtheta2, torque, out=ddtheta2)
        sub(ddtheta2, products[0], out=ddtheta2)
        sub(ddtheta2, phi2, out=ddtheta2)
        square(d2, out=square_d2)
        div(square_d2, d1, out=ratio)
        sub(c["dd2_den"], ratio, out=ratio)
        div(ddtheta2, ratio, out=ddtheta2)
        # ddtheta1 = -(d2 ddtheta2 + phi1) / d1
        mul(d2, ddtheta2, out=ddtheta1)
        add(ddtheta1, phi1, out=ddtheta1)
        np.negative(ddtheta1, out=ddtheta1)
        div(ddtheta1, d1, out=ddtheta1)
        np.copyto(rates, velocities)  # d/dt (theta1, theta2)
        return out


class Integrator:
    """One control step of ``n`` trials: gymnasium's ``rk4`` over [0, DT], then wrap and clip.

    ``integrate(y, torque)`` writes the RK4 result from ``y`` [4, n] into ``raw``;
    ``settle(y, turns, offset)`` checks it (NaN or beyond ``max_abs``: diverged), copies
    it into ``y``, wraps both angles and clips both velocities, and counts the whole turns
    the wrap took off theta1, so the caller can keep theta1 unwrapped.
    """

    def __init__(self, n: int, max_abs: float = 1e6):
        self.n = n
        self.derivatives = Derivatives(n)
        self.k = np.empty((4, 4, n))  # k1 .. k4
        self._stages = tuple(self.k)  # their views, made once
        self.point = np.empty((4, n))  # where the next derivative is taken
        self.raw = np.empty((4, n))
        # gymnasium's rk4 over t = [0, dt]: dt = t[1] - t[0], dt2 = dt / 2.0
        dt = DT - 0
        self.dt, self.dt2, self.dt6 = _scalar(dt), _scalar(dt / 2.0), _scalar(dt / 6.0)
        self.two = _scalar(2)
        full = lambda *values: np.repeat(np.array(values)[:, None], n, axis=1)  # noqa: E731
        # |raw| <= these: no angle to wrap, no velocity beyond max_abs (diverged)
        self._limits = full(pi, pi, max_abs, max_abs)
        self.max_abs = max_abs
        self._abs = np.empty((4, n))
        self._within = np.empty((4, n), dtype=bool)
        self._mask = np.empty(n, dtype=bool)
        self._low = full(-MAX_VEL_1, -MAX_VEL_2)
        self._high = full(MAX_VEL_1, MAX_VEL_2)

    def integrate(self, y: np.ndarray, torque: np.ndarray) -> np.ndarray:
        """Write ``rk4(_dsdt, (y, torque), [0, DT])`` into ``raw`` [4, n]; return it:
        ``y0 + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)`` with k2, k3 at ``y0 + dt2 * k``
        and k4 at ``y0 + dt * k3`` (the torque's derivative is 0: it passes unchanged)."""
        derivs, point, raw = self.derivatives, self.point, self.raw
        add, mul = np.add, np.multiply
        k1, k2, k3, k4 = self._stages
        derivs(y, torque, k1)
        add(mul(k1, self.dt2, out=point), y, out=point)
        derivs(point, torque, k2)
        add(mul(k2, self.dt2, out=point), y, out=point)
        derivs(point, torque, k3)
        add(mul(k3, self.dt, out=point), y, out=point)
        derivs(point, torque, k4)
        add(mul(k2, self.two, out=raw), k1, out=raw)
        add(raw, mul(k3, self.two, out=point), out=raw)
        add(raw, k4, out=raw)
        add(mul(raw, self.dt6, out=raw), y, out=raw)
        return raw

    def settle(self, y: np.ndarray, turns: np.ndarray, offset: np.ndarray) -> int:
        """Set ``y`` [4, n] to ``raw`` wrapped and clipped (AcrobotEnv.step), add theta1's
        wrapped turns to ``turns`` (int64 [n]) and set ``offset`` [n] to them times 2 pi;
        return -1, or the first trial whose ``raw`` is NaN or beyond ``max_abs`` (then
        nothing is changed: gymnasium's wrap would loop forever on an infinite angle)."""
        raw, magnitude = self.raw, self._abs
        np.abs(raw, out=magnitude)
        if np.less_equal(magnitude, self._limits, out=self._within).all():
            np.copyto(y, raw)  # the common case: nothing to wrap
        else:  # an angle to wrap, or a diverged trial
            sane = np.isfinite(raw).all(axis=0) & (magnitude < self.max_abs).all(axis=0)
            if not sane.all():
                return int(np.flatnonzero(~sane)[0])
            np.copyto(y, raw)
            turns += wrap(y[0], self._mask)
            wrap(y[1], self._mask)
            np.multiply(turns, TWO_PI, out=offset)
        velocities = y[2:]
        np.maximum(velocities, self._low, out=velocities)  # bound(x, -MAX_VEL, MAX_VEL)
        np.minimum(velocities, self._high, out=velocities)
        return -1


def wrap(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Wrap ``x`` [n] onto [-pi, pi] in place as gymnasium's ``wrap(x, -pi, pi)`` does
    (subtract, then add, 2 pi while outside); return the turns taken off (int64 [n])."""
    low, high = -pi, pi
    diff = high - low  # TWO_PI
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
