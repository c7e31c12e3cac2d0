"""The cartpole domain of the lockstep engine (``lsq.engine``), and its engine.

``CartpoleDomain`` tells the generic engine what the cartpole is: the suite's model
(``lsq.cartpole.domain``), the slide-motor control of each discrete force, the start
(hanging still and centred, or given (x, q, dx, dq) rows), the suite's ``swingup`` reward
and the discretisation (``lsq.cartpole.discretise``).  The metrics' angle is the pole's,
measured from hanging (q - pi, unwrapped: the suite's hinge is unbounded), its velocity
dq; a trial is at the target inside the suite's sparse swing-up goal (|x| <= 0.25 m and
cos q >= 0.995).  One control step is one physics step (the suite's).  The domain keeps
no per-trial state between steps: ``reset`` and ``observe`` read only the state rows (and
the actions) they are given, so a reset of any subset of rows is a full reset of them.

Equivalence: a trial's trajectory is bitwise the one ``dm_control.suite.load("cartpole",
"swingup")`` produces from the same start for the same actions, at the rail's end stops
too, and its rewards agree to 1e-12 (``tests/test_cartpole_engine.py``).  At a stop (the
slider's joint limit, the model's only constraint) the suite's environment warm-starts
MuJoCo's constraint solver from its previous step's acceleration, which
``mujoco.rollout`` neither takes back nor returns; the domain therefore sets
``warmstart = True`` and the engine steps it on ``mujoco.batch.Batch``, each trial
carrying its own ``qacc_warmstart`` (zeroed by its reset, as the suite's
``mj_resetData``), independent of the other trials in its chunk.
"""

from __future__ import annotations

import numpy as np

from lsq import engine as lockstep
from lsq.cartpole.config import SLIDER_RANGE, CartpoleTaskConfig
from lsq.cartpole.discretise import n_actions, n_states
from lsq.cartpole.domain import (
    CART_MARGIN,
    HANGING,
    JOINTS,
    RATE_MARGIN,
    Reward,
    get_model_and_assets,
    initial_state,
)
from lsq.engine import StepOutcome
from lsq.tabular import SuiteDomain


class CartpoleDomain(SuiteDomain):
    """The cartpole for ``n_trials`` trials: model, controls, reward, discretiser, target
    (the suite domains' common part: ``lsq.tabular.SuiteDomain``)."""

    suite = "cartpole"
    joints = JOINTS
    start = HANGING
    model_and_assets = staticmethod(get_model_and_assets)
    # Step on mujoco.batch, carrying each trial's solver warmstart as the suite's
    # Environment does (bitwise at the end stops too; lsq.engine).
    warmstart = True

    def __init__(self, cfg: CartpoleTaskConfig, n_trials: int):
        super().__init__(cfg, n_trials, cfg.forces)
        rail = tuple(float(v) for v in self.model.joint("slider").range)
        if rail != SLIDER_RANGE:
            raise ValueError(f"the suite's slider spans {rail}, the config assumes {SLIDER_RANGE}")
        self.n_states = n_states(cfg)
        self.n_actions = n_actions(cfg)
        self.reward = Reward(self.controls[:, 0])
        # _fill's constants: the columns it reads, the gaussians' exponents, the goal's bounds.
        (self._x, self._q), (self._dx, self._dq) = self._qpos, self._qvel
        self._kx, self._kv = (float(np.log(0.1) / m**2) for m in (CART_MARGIN, RATE_MARGIN))
        self._control_factor = self.reward.small_control / 8
        self._at_rest = self.reward.at_rest / 8
        low, high = Reward.cart_range
        if low != -high:
            raise ValueError(f"the suite's cart range {Reward.cart_range} is not symmetric")
        self._cart_bound = high
        self._cosine_bound = Reward.cosine_range[0]
        self._work = None

    def draw_initial(self, rngs):
        """Return the episode's start rows (None: hanging still), see
        ``lsq.cartpole.domain.initial_state``."""
        return initial_state(self.cfg, rngs)

    def reset(self, state: np.ndarray, out: StepOutcome, initial=None) -> None:
        """Start every row of ``state`` at ``initial`` [n, 4] (x, q, dx, dq), by default
        hanging still with the cart centred; the start's reward is that of its state with
        the control at rest (0, as after the suite's reset)."""
        n = len(state)
        if initial is None:
            start = np.zeros((n, 4))
            start[:, :2] = HANGING
        else:
            start = np.asarray(initial, dtype=float)
            if start.shape != (n, 4):
                raise ValueError(f"initial must be [{n}, 4] (x, q, dx, dq), got {start.shape}")
        for k, column in enumerate(self._qpos + self._qvel):
            state[:, column] = start[:, k]
        self._fill(state, np.full(n, self._at_rest), out)

    def observe(self, state: np.ndarray, actions, out: StepOutcome) -> None:
        """Fill ``out`` from the state rows reached by ``actions``."""
        self._fill(state, self._control_factor[actions], out)

    def _fill(self, state: np.ndarray, control_factor: np.ndarray, out: StepOutcome) -> None:
        """The reward (``Reward.dense``), goal flag, angle and discrete state
        (``discretise``) of each row, in few NumPy calls: the engine calls it every step.

        The reward is (cos q + 1) f (1 + exp(k_x x^2)) (1 + exp(k_v dq^2)) with f the
        action's small_control / 8 (the suite's three halvings, exact) and k = -ln(10) /
        margin^2: the suite's product up to rounding (tested to 1e-12).  The bins are
        ``discretise``'s operations on the same numbers, so equal to it.  Buffers are
        sized on first use (a reset may pass a subset of the rows)."""
        n = len(state)
        if self._work is None or len(self._work) != n:
            self._buffers(n)
        near, far, cosine = self._near, self._far, self._cosine
        work, index = self._work, self._index
        cart, hinge = state[:, self._x], state[:, self._q]
        cart_rate, hinge_rate = state[:, self._dx], state[:, self._dq]
        cfg = self.cfg
        # reward (one-dimensional float ufuncs with float scalars: the fast NumPy loops)
        np.cos(hinge, out=cosine)
        for value, exponent, factor in ((cart, self._kx, near), (hinge_rate, self._kv, far)):
            np.square(value, out=factor)
            factor *= exponent
            np.exp(factor, out=factor)
            factor += 1.0
        np.add(cosine, 1.0, out=work)
        work *= control_factor
        work *= near
        np.multiply(work, far, out=out.rewards)
        # the suite's sparse goal (its cart range is symmetric: |x| <= 0.25)
        np.abs(cart, out=work)
        np.less_equal(work, self._cart_bound, out=out.at_target)
        out.at_target &= cosine >= self._cosine_bound
        # the metrics' angle from hanging and its rate
        np.subtract(hinge, np.pi, out=out.angle)
        np.copyto(out.velocity, hinge_rate)
        # the discrete state: ((bin_a * p + bin_x) * v + class_cart) * v + class_pole
        np.mod(hinge, 2 * np.pi, out=work)
        work *= cfg.angle_bins / (2 * np.pi)
        np.floor(work, out=work)
        np.minimum(work, float(cfg.angle_bins - 1), out=work)
        np.multiply(work, float(cfg.position_bins), out=index)
        low, high = SLIDER_RANGE
        np.subtract(cart, low, out=work)
        work *= cfg.position_bins / (high - low)
        np.floor(work, out=work)
        np.minimum(work, float(cfg.position_bins - 1), out=work)
        np.maximum(work, 0.0, out=work)
        index += work
        if cfg.velocity_sign:  # heaviside(r, 1) is the class: 1 for r >= 0, 0 below
            index *= 2.0
            index += np.heaviside(cart_rate, 1.0, out=work)
            index *= 2.0
            index += np.heaviside(hinge_rate, 1.0, out=work)
        out.states[...] = index

    def _buffers(self, n: int) -> None:
        self._near = np.empty(n)  # 1 + the cart position's gaussian
        self._far = np.empty(n)  # 1 + the pole rate's gaussian
        self._cosine = np.empty(n)
        self._work = np.empty(n)
        self._index = np.empty(n)


class LockstepEngine(lockstep.DomainEngine):
    """Steps ``n_trials`` cartpole trials in lockstep (``lsq.engine.LockstepEngine``).

    ``reset(initial=None)`` puts every trial at ``initial`` (hanging still and centred by
    default); ``step(actions)`` applies one discrete force per trial for one control step.
    """

    DOMAIN = CartpoleDomain


# The suite's model, its state rows hanging still and centred at time 0, and the
# benchmarks' open loop of slide-motor controls [n, control_steps, 1] from there, on
# mujoco.batch with each trial's warmstart carried (lsq.tabular.SuiteDomain).
build_model = CartpoleDomain.build_model
start_state = CartpoleDomain.start_state
open_loop_physics = CartpoleDomain.open_loop_physics
