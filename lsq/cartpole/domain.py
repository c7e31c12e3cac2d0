"""dm_control's cartpole swing-up, as shipped: its model, its start and its reward, vectorised.

Nothing of the physics is ours: ``get_model_and_assets`` is
``dm_control.suite.cartpole.get_model_and_assets`` (the suite's one-pole MJCF, read from
the installed package), and ``load`` is ``dm_control.suite.load("cartpole", "swingup")``.
The suite's coordinates: ``slider`` the cart position x (m, 0 at the rail's centre),
``hinge_1`` the pole angle q (0 pointing up, pi hanging), both unbounded in qpos.

Start (``Balance.initialize_episode`` with swing_up=True): x = 0.01 n_1, q = pi + 0.01
n_2, (dx, dq) = 0.01 (n_3, n_4), with n_i independent standard normals (the suite's
``qpos[2:]`` term draws nothing for one pole).  ``initial_state`` draws the same
distribution from each trial's own Generator, four normals per trial in the suite's
order; its mean (hanging still, centred) is the engine's default start.

Reward (``Balance._get_reward(physics, sparse=False)``, the ``swingup`` task)::

    upright * small_control * small_velocity * centered
    upright = (cos q + 1) / 2
    centered = (1 + tolerance(x, margin=2)) / 2
    small_control = (4 + tolerance(u, margin=1, value_at_margin=0, sigmoid="quadratic")) / 5
    small_velocity = (1 + tolerance(dq, margin=5)) / 2

with u the control applied in the step and ``tolerance`` the suite's gaussian around 0,
exp(-(d/m)^2 ln 10) at a distance d (0.1 at the margin m).  ``Reward`` evaluates it with
the suite's own formula (same operations, so it agrees to the last bits, tested to
1e-12) vectorised over trials; the small_control factor is the suite's ``tolerance`` of
each discrete control, computed once.  The suite's sparse goal (``swingup_sparse``'s
reward 1): cart in ``Balance._CART_RANGE`` (|x| <= 0.25) and cos q in
``Balance._ANGLE_COSINE_RANGE`` ([0.995, 1]); ``Reward.in_goal`` tests it, the
thresholds read from the suite's class.
"""

from __future__ import annotations

import numpy as np
from dm_control import suite
from dm_control.suite import cartpole
from dm_control.utils import rewards

from lsq.cartpole.config import CartpoleTaskConfig

get_model_and_assets = cartpole.get_model_and_assets
SUITE_TASK = "swingup"
JOINTS = ("slider", "hinge_1")
HANGING = (0.0, np.pi)  # (x, q): the cart centred, the pole hanging straight down
# Balance.initialize_episode (swing_up=True): the standard deviation of x, q - pi, dx, dq.
START_SCALE = 0.01
# Balance._get_reward's margins: of the cart position (m) and of the pole's rate (rad/s).
CART_MARGIN = 2.0
RATE_MARGIN = 5.0
# rewards.tolerance's gaussian sigmoid: exp(-0.5 (d scale)^2), worth 0.1 at d = 1.
GAUSSIAN_SCALE = float(np.sqrt(-2 * np.log(0.1)))


def load(cfg: CartpoleTaskConfig | None = None, random=None):
    """Return the suite's own ``cartpole`` ``swingup`` environment (its 10-s, 1000-step
    episodes and its random start); ``cfg`` changes nothing of it."""
    return suite.load("cartpole", SUITE_TASK, task_kwargs={"random": random})


def small_control(controls) -> np.ndarray:
    """Return the reward's small_control factor of each control, by the suite's formula."""
    value = rewards.tolerance(
        np.asarray(controls, dtype=float), margin=1, value_at_margin=0, sigmoid="quadratic"
    )
    return (4 + value) / 5


class Reward:
    """The suite's dense swing-up reward and sparse goal, vectorised over trials.

    ``dense`` mirrors ``Balance._get_reward(physics, sparse=False)`` operation by
    operation on arrays, with the action's small_control factor taken from a table.
    """

    cart_range = cartpole.Balance._CART_RANGE
    cosine_range = cartpole.Balance._ANGLE_COSINE_RANGE

    def __init__(self, controls):
        self.small_control = small_control(controls)  # [n_actions]
        self.at_rest = float(small_control([0.0])[0])  # ctrl 0 (the reset's): 1

    def dense(self, cart, cosine, rate, control_factor) -> np.ndarray:
        """Return the swing-up reward of each trial; ``control_factor`` is its
        small_control (``self.small_control[actions]``, or ``self.at_rest``)."""
        upright = (np.asarray(cosine) + 1) / 2
        centered = (1 + _gaussian(cart, CART_MARGIN)) / 2
        small_velocity = (1 + _gaussian(rate, RATE_MARGIN)) / 2
        return upright * control_factor * small_velocity * centered

    def in_goal(self, cart, cosine) -> np.ndarray:
        """Return whether each trial is inside the suite's sparse swing-up goal."""
        cart, cosine = np.asarray(cart), np.asarray(cosine)
        low, high = self.cart_range
        cos_low, cos_high = self.cosine_range
        return (low <= cart) & (cart <= high) & (cos_low <= cosine) & (cosine <= cos_high)


def _gaussian(x, margin: float) -> np.ndarray:
    """``rewards.tolerance(x, margin=margin)`` (bounds (0, 0), gaussian): its operations,
    in its order (d = |x| / margin; the sign of x does not change (d scale)^2)."""
    d = np.asarray(x, dtype=float) / margin
    return np.exp(-0.5 * (d * GAUSSIAN_SCALE) ** 2)


def initial_state(cfg: CartpoleTaskConfig, rngs) -> np.ndarray | None:
    """Return each trial's start (x, q, dx, dq) [n, 4] for ``initial_state=suite`` (the
    suite's swing-up distribution: four standard normals per trial from its generator in
    ``rngs``, in the suite's order), or None (hanging still, centred: the engine's default)."""
    if cfg.initial_state == "hanging":
        return None
    if not rngs:
        return np.empty((0, 4))
    noise = START_SCALE * np.stack([rng.standard_normal(4) for rng in rngs])
    noise[:, 1] += np.pi
    return noise
