"""Acrobot-v1's lockstep domain and engine: numpy arrays [n_trials], no MuJoCo.

``LockstepEngine(cfg, n_trials, threads=1)`` implements the loop's engine contract
(``lsq.engine``; ``lsq.td.learn`` drives it): ``reset``, ``reset_trials`` (only the
masked trials to their start), ``step`` (one 0.2-s RK4 step of every trial,
``lsq.acrobot_v1.dynamics``) and ``outcome``, with ``outcome.terminal`` set where the
step reached gymnasium's goal (-cos(theta1) - cos(theta1 + theta2) > 1).  The step limit
(gymnasium's 500-step ``TimeLimit``) is the loop's: ``task.episode_steps``.

``AcrobotV1Domain`` says what the loop needs to know: reward bounds (-1, 0), the goal as
the target (``at_target`` = terminal, success = one step there), the loop detector's
options, the episode table's columns, and the start: ``draw_initial(rngs)`` draws each
trial's uniform [-0.1, 0.1]^4 start from its own Generator exactly as gymnasium's
``AcrobotEnv.reset`` does (``uniform(low=-0.1, high=0.1, size=(4,))``, cast to float32);
``initial=None`` is the default start, all zeros (hanging still: greedy evaluations).
With ``variants`` ((config, trials) of consecutive groups, configs that differ only in
their bins, ``AcrobotV1TaskConfig.state_fields``) each group's trials get their own
grid's states (``lsq.tabular.VariantGrids``) and ``n_states`` is the largest grid's.

The outcome's metric angle is theta1 unwrapped (0 hanging straight down; the wrap's
whole turns added back), its velocity dtheta1; the reward is gymnasium's, -1.0 per step
and 0.0 on the step that reaches the goal (at a reset: that of the start).

Equivalence: a trial's trajectory is bitwise ``gymnasium.make("Acrobot-v1")``'s from the
same start under the same actions (``tests/test_acrobot_v1.py``), and depends neither on
the other trials nor on the chunk size (every operation is elementwise).  ``threads`` is
accepted for the contract and unused: one numpy thread steps every trial.
"""

from __future__ import annotations

import numpy as np

from lsq.acrobot_v1.config import AcrobotV1TaskConfig
from lsq.acrobot_v1.discretise import Discretiser, n_actions
from lsq.acrobot_v1.dynamics import DT, GOAL_HEIGHT, Integrator
from lsq.engine import MAX_ABS_STATE, SimulationDiverged, StepOutcome, check_chunk
from lsq.metrics import GOAL_GREEDY_COLUMNS
from lsq.tabular import GoalDomain, VariantGrids, check_state_variants

# gymnasium's AcrobotEnv.reset: each state variable uniform on [low, high], then float32.
START_LOW, START_HIGH = -0.1, 0.1
STATE_COLUMNS = ("theta1", "theta2", "dtheta1", "dtheta2")


class AcrobotV1Domain(GoalDomain):
    """Acrobot-v1 for the loop: reward bounds, target, metrics' options and columns, start
    (a goal domain's options and columns: ``lsq.tabular.GoalDomain``; success is the goal
    reached)."""

    terminates = True
    # The bounds of one step's reward (LS-Q and UCB-Q normalise Q by them, lsq.td.agents).
    reward_bounds = (-1.0, 0.0)
    state_columns = STATE_COLUMNS
    greedy_columns = {**GOAL_GREEDY_COLUMNS, "greedy_steps": "steps"}

    def __init__(self, cfg: AcrobotV1TaskConfig, n_trials: int, variants=None):
        self.cfg = cfg
        self.n_trials = n_trials
        self.n_actions = n_actions(cfg)
        self.torques = np.asarray(cfg.torques, dtype=float)
        if variants is None:
            self.discretise = Discretiser(cfg)
        else:  # trials in groups, each its state variant's grid (lsq.tabular.VariantGrids)
            configs, sizes = zip(*variants, strict=True)
            if sum(sizes) != n_trials:
                raise ValueError(f"state variants of {sum(sizes)} trials for {n_trials}")
            check_state_variants(cfg, configs, cfg.state_fields)
            self.discretise = VariantGrids([Discretiser(c) for c in configs], sizes)
        self.n_states = self.discretise.n_states

    def draw_initial(self, rngs) -> np.ndarray:
        """Return the start [k, 4] of the trials whose Generators ``rngs`` are given, four
        draws from each as gymnasium's ``reset`` makes them (float32 values, as float64)."""
        starts = [
            rng.uniform(low=START_LOW, high=START_HIGH, size=(4,)).astype(np.float32)
            for rng in rngs
        ]
        return np.array(starts, dtype=float).reshape(len(starts), 4)

    def observe(
        self, y: np.ndarray, offset: np.ndarray, out: dict, scratch=None, rows=None
    ) -> None:
        """Fill ``out`` (arrays [n]: states, rewards, angle, velocity, at_target) from
        states ``y`` [4, n] and theta1's unwrapping ``offset`` [n] (2 pi times the turns
        the wrap took off) of every trial, or of the trials ``rows``; ``scratch``
        (``self.scratch(n)``) spares the allocations."""
        scratch = self.scratch(y.shape[1]) if scratch is None else scratch
        # the goal, -cos(t1) - cos(t2 + t1) > 1 (AcrobotEnv._terminal), as
        # cos(t1) + cos(t2 + t1) < -1: (-a) - b is -(a + b) exactly
        trig = scratch["trig"]
        np.cos(y[0], out=trig[0])
        np.add(y[1], y[0], out=trig[1])
        np.cos(trig[1], out=trig[1])
        np.add(trig[0], trig[1], out=trig[0])
        np.less(trig[0], -GOAL_HEIGHT, out=out["at_target"])
        np.subtract(out["at_target"], 1.0, out=out["rewards"])  # -1.0, or 0.0 at the goal
        np.add(y[0], offset, out=out["angle"])
        np.copyto(out["velocity"], y[2])
        self.discretise(y, out=out["states"], scratch=scratch["index"], rows=rows)

    @staticmethod
    def scratch(n: int) -> dict[str, np.ndarray]:
        """Return the work buffers of ``observe`` for ``n`` trials."""
        return {"trig": np.empty((2, n)), "index": np.empty((4, n))}


class LockstepEngine:
    """Steps ``n_trials`` Acrobot-v1 trials in lockstep; see the module docstring.

    ``state`` is the [n_trials, 4] view (theta1, theta2, dtheta1, dtheta2: gymnasium's
    ``env.unwrapped.state``) of the engine's [4, n_trials] array; ``steps`` counts each
    trial's control steps since its start.
    """

    def __init__(self, cfg: AcrobotV1TaskConfig, n_trials: int, *, threads: int = 1, variants=None):
        check_chunk(n_trials, threads)
        self.cfg = cfg
        self.domain = AcrobotV1Domain(cfg, n_trials, variants)
        self.n_trials = n_trials
        self.threads = threads
        self.n_states = self.domain.n_states
        self.n_actions = self.domain.n_actions
        self.control_period = DT
        self._y = np.zeros((4, n_trials))
        self._turns = np.zeros(n_trials, dtype=np.int64)  # theta1's wraps, for the angle
        self._offset = np.zeros(n_trials)  # 2 pi times them
        self._torque = np.empty(n_trials)
        self._integrator = Integrator(n_trials, max_abs=MAX_ABS_STATE)
        self.steps = np.zeros(n_trials, dtype=np.int64)
        self.outcome = StepOutcome.zeros(n_trials, target=True, terminal=True)
        self._fields = {k: getattr(self.outcome, k) for k in _OBSERVED}
        self._scratch = self.domain.scratch(n_trials)

    def close(self) -> None:
        """Nothing to release (the contract's engines may hold threads)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def state(self) -> np.ndarray:
        """The [n_trials, 4] view of every trial's state (theta1, theta2, dtheta1, dtheta2)."""
        return self._y.T

    def physics_state(self) -> np.ndarray:
        """Return a copy of every trial's state [n_trials, 4]."""
        return self._y.T.copy()

    def reset(self, initial=None) -> np.ndarray:
        """Put every trial at ``initial`` [n_trials, 4] (None: all zeros, hanging still);
        return the discrete states."""
        self.reset_trials(np.ones(self.n_trials, dtype=bool), initial)
        return self.outcome.states.copy()

    def reset_trials(self, mask, initial=None) -> None:
        """Put the trials where ``mask`` [n_trials] is True at ``initial`` [k, 4] (k =
        mask.sum(), in order; None: all zeros) and refill their rows of ``outcome`` for the
        start (terminal False); the other trials and their rows are untouched."""
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.n_trials,):
            raise ValueError(f"mask has shape {mask.shape}, need ({self.n_trials},)")
        rows = np.flatnonzero(mask)
        k = len(rows)
        start = np.zeros((k, 4)) if initial is None else np.asarray(initial, dtype=float)
        if start.shape != (k, 4):
            raise ValueError(f"initial has shape {start.shape}, need ({k}, 4)")
        self._y[:, rows] = start.T
        self._turns[rows] = 0
        self._offset[rows] = 0.0
        self.steps[rows] = 0
        self.outcome.terminal[rows] = False
        observed = {key: np.empty_like(value[rows]) for key, value in self._fields.items()}
        self.domain.observe(self._y[:, rows], self._offset[rows], observed, rows=rows)
        for key, value in observed.items():
            self._fields[key][rows] = value

    def step(self, actions: np.ndarray) -> StepOutcome:
        """Apply each trial's torque ``actions`` (int [n_trials]) for one 0.2-s step; return
        the outcome (arrays overwritten by the next call: copy what you keep)."""
        np.take(self.domain.torques, actions, out=self._torque)
        raw = self._integrator.integrate(self._y, self._torque)
        self.steps += 1
        diverged = self._integrator.settle(self._y, self._turns, self._offset)
        if diverged >= 0:
            detail = f"(state before the wrap {raw[:, diverged].tolist()})"
            raise SimulationDiverged(diverged, int(self.steps[diverged]), detail)
        self.domain.observe(self._y, self._offset, self._fields, self._scratch)
        np.copyto(self.outcome.terminal, self.outcome.at_target)
        return self.outcome


_OBSERVED = ("states", "rewards", "angle", "velocity", "at_target")
