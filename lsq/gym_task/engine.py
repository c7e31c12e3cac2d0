"""A gymnasium task's lockstep domain and engine: gymnasium's own vector env, the loop's resets.

``LockstepEngine(cfg, n_trials, threads=1)`` keeps the loop's engine contract
(``lsq.engine``; ``lsq.td.learn`` drives it) over ``gymnasium.make_vec(task.id,
n_trials)``: ``reset``, ``reset_trials`` (only the masked trials, each from its own seed),
``step`` and ``outcome`` (``terminal``: the environment's ``terminated``).  The loop, not
gymnasium, decides when a trial resets, so the vector env runs with autoreset
``DISABLED`` and resets through ``reset(seed=[...], options={"reset_mask": mask})``.

Which vector env (``task.vectorization``): ``auto`` takes the environment's native
vector env (``vector_entry_point``) only where it can be built with autoreset
``DISABLED`` (so each env resets alone, from its own seed), else ``SyncVectorEnv``, the
single environments of ``gymnasium.make`` stepped in turn.  CartPole-v1's native
``CartPoleVectorEnv`` cannot: it autoresets on the next step (``NEXT_STEP`` only), and its
``reset`` restarts every env from one shared stream, so a trial could neither keep its
own stream nor reset when the loop's episode ends; ``auto`` takes ``SyncVectorEnv`` for
it, bitwise the single env by construction.  ``vector_entry_point`` steps it by hand
instead (``CartPoleByHand``: a reset writes the single env's seeded start into the
trial's column and no env is left armed for autoreset), bitwise that vector env stepped
so; it need not equal the single env in the last bit (numpy's vectorised sine and cosine
on arrays against the C library's on scalars; a step agrees within 1e-12 from the same
state, ``tests/test_gym_task.py``), which is why ``auto`` does not take it.

``GymDomain`` says what the loop needs to know: the declared reward bounds, the success
condition as the target (``at_target``: ``terminated``, or with ``task.success:
time_limit`` the step limit reached without terminating; a success is one such step),
the loop detector's options, the episode table's columns, and the start:
``draw_initial(rngs)`` draws each trial's reset seed from its own Generator (its INITIAL
stream, ``lsq.seeding``), so its starts are gymnasium's own ``reset(seed=...)``;
``initial=None`` resets from ``task.evaluation_seed`` (the greedy evaluations' start).

Equivalence: a trial's observations, rewards, ``terminated`` and ``truncated`` are
bitwise those of a plain loop over ``gymnasium.make(task.id)`` reset with the same seeds
and given the same actions (``tests/test_gym_task.py``): SyncVectorEnv steps exactly
such environments, one per trial, so a trial depends neither on the others nor on the
chunk size.  ``threads`` is accepted for the contract and unused.
"""

from __future__ import annotations

import numpy as np

from lsq.engine import MAX_ABS_STATE, SimulationDiverged, StepOutcome
from lsq.gym_task.config import GymTaskConfig
from lsq.gym_task.discretise import Discretiser, n_states
from lsq.metrics import GOAL_DROPPED_COLUMNS, GOAL_GREEDY_COLUMNS
from lsq.validation import ConfigError

SEED_RANGE = 2**63  # reset seeds drawn from [0, 2^63): any int gymnasium's np_random takes


class GymDomain:
    """A gymnasium task for the loop: reward bounds, target, metrics' options and columns,
    start."""

    has_target = True
    terminates = True
    dropped_columns = GOAL_DROPPED_COLUMNS
    greedy_columns = {**GOAL_GREEDY_COLUMNS, "greedy_steps": "steps"}

    def __init__(self, cfg: GymTaskConfig, n_trials: int):
        self.cfg = cfg
        self.n_trials = n_trials
        self.n_states = n_states(cfg)
        self.reward_bounds = (cfg.reward_low, cfg.reward_high)
        self.discretise = Discretiser(cfg)

    def metric_options(self) -> dict:
        """Return the EpisodeAccumulator options: the loop detector's window and period,
        and the success run (one step)."""
        return {
            "window": self.cfg.loop_window,
            "max_period": self.cfg.loop_max_period,
            "success_steps": self.cfg.success_steps,
        }

    def draw_initial(self, rngs) -> np.ndarray:
        """Return the reset seeds [k] (int64) of the trials whose Generators ``rngs`` are
        given, one draw from each."""
        return np.array([rng.integers(SEED_RANGE) for rng in rngs], dtype=np.int64)


def make_vector_env(cfg: GymTaskConfig, n_trials: int):
    """Return the trials' vector env as a stepper (``reset_rows``, ``step``, ``env``).

    ``auto``: the native vector env where it can be built with autoreset DISABLED, else
    the synchronous one (with autoreset DISABLED); ``sync``: the synchronous one;
    ``vector_entry_point``: the native one, with autoreset DISABLED or, for
    CartPoleVectorEnv, stepped by hand (``CartPoleByHand``; module docstring)."""
    import gymnasium
    from gymnasium.vector import AutoresetMode

    disabled = {"autoreset_mode": AutoresetMode.DISABLED}
    has_native = gymnasium.spec(cfg.id).vector_entry_point is not None
    if cfg.vectorization != "sync" and has_native:
        try:  # a native vector env takes its options as the constructor's kwargs
            env = gymnasium.make_vec(
                cfg.id, n_trials, vectorization_mode="vector_entry_point", **disabled
            )
        except (TypeError, gymnasium.error.Error):  # it takes no autoreset mode
            env = None
        if env is not None and env.metadata.get("autoreset_mode") == AutoresetMode.DISABLED:
            return MaskedResets(env)
        if env is not None:
            env.close()
    if cfg.vectorization == "vector_entry_point":
        if has_native:
            native = gymnasium.make_vec(cfg.id, n_trials, vectorization_mode="vector_entry_point")
            if CartPoleByHand.fits(native):
                return CartPoleByHand(native, cfg.id)
            native.close()
        raise ConfigError(
            f"task.vectorization='vector_entry_point': {cfg.id} has no native vector env "
            "that can leave resets to the loop; use auto or sync"
        )
    # copy=False: the engine copies each observation into its own state at once
    sync = {**disabled, "copy": False}
    env = gymnasium.make_vec(cfg.id, n_trials, vectorization_mode="sync", vector_kwargs=sync)
    return MaskedResets(env)


class MaskedResets:
    """A vector env with autoreset DISABLED: each env resets alone, from its own seed,
    through gymnasium's ``reset(seed=[...], options={"reset_mask": mask})``."""

    def __init__(self, env):
        self.env = env

    def reset_rows(self, mask: np.ndarray, rows: np.ndarray, seeds: list[int]) -> np.ndarray:
        """Reset the envs ``rows`` (``mask``'s) from ``seeds``; return every env's
        observation (the vector env's own array: copy what you keep)."""
        if len(rows) == len(mask):
            observation, _ = self.env.reset(seed=seeds)
        else:
            full: list[int | None] = [None] * len(mask)
            for row, seed in zip(rows.tolist(), seeds, strict=True):
                full[row] = seed
            observation, _ = self.env.reset(seed=full, options={"reset_mask": mask})
        return np.asarray(observation)

    def step(self, actions):
        """Step every env (gymnasium's ``step``)."""
        return self.env.step(actions)

    def close(self) -> None:
        self.env.close()


class CartPoleByHand:
    """CartPoleVectorEnv stepped by hand (``task.vectorization: vector_entry_point``).

    It autoresets on the next step only and restarts every env from one shared stream,
    so the loop's resets are made by hand: a reset env's state is the one
    ``gymnasium.make(id).reset(seed=...)`` draws (its float64 ``state``), written into
    the vector env's column with its step count and done flag cleared, and no env is
    ever left done before a step (``prev_done`` cleared), so gymnasium's autoreset never
    fires.  The steps are the vector env's own (numpy on arrays: within 1e-12 of the
    single env's from the same state, not necessarily bitwise)."""

    def __init__(self, env, env_id: str):
        import gymnasium

        self.env = env
        self.vector = env.unwrapped
        self.single = gymnasium.make(env_id)
        self.vector.reset(seed=0)  # allocates the state, steps and done arrays

    @staticmethod
    def fits(env) -> bool:
        """Return whether ``env`` is gymnasium's CartPoleVectorEnv."""
        from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv

        return isinstance(env.unwrapped, CartPoleVectorEnv)

    def reset_rows(self, mask: np.ndarray, rows: np.ndarray, seeds: list[int]) -> np.ndarray:
        """Put the envs ``rows`` (``mask``'s) at the single env's seeded starts; return
        every env's observation (float32, as the vector env returns it)."""
        vector = self.vector
        for row, seed in zip(rows.tolist(), seeds, strict=True):
            self.single.reset(seed=seed)
            vector.state[:, row] = self.single.unwrapped.state
        vector.steps[mask] = 0
        vector.prev_done[mask] = False
        return vector.state.T.astype(np.float32)

    def step(self, actions):
        """Step every env, none of them autoreset."""
        self.vector.prev_done[...] = False
        return self.env.step(actions)

    def close(self) -> None:
        self.env.close()
        self.single.close()


class LockstepEngine:
    """Steps ``n_trials`` trials of a gymnasium environment in lockstep (module docstring).

    ``state`` is the [n_trials, dim] array of every trial's last observation (as
    gymnasium returned it); ``terminated`` and ``truncated`` its last step's flags;
    ``steps`` counts each trial's steps since its reset.
    """

    def __init__(self, cfg: GymTaskConfig, n_trials: int, *, threads: int = 1):
        if n_trials < 1 or threads < 1:
            raise ValueError(f"need n_trials >= 1 and threads >= 1, got {n_trials}, {threads}")
        self.cfg = cfg
        self.domain = GymDomain(cfg, n_trials)
        self.n_trials = n_trials
        self.threads = threads
        self.n_states = self.domain.n_states
        self.control_period = cfg.control_period
        self._values = cfg.action_values
        self._stepper = make_vector_env(cfg, n_trials)
        self.env = self._stepper.env
        space = self.env.single_action_space
        if self._values is None:
            self.n_actions = int(space.n)
            self._start = int(space.start)
        else:
            self.n_actions = len(self._values)
        self.state = np.zeros((n_trials, *self.env.single_observation_space.shape))
        self.terminated = np.zeros(n_trials, dtype=bool)
        self.truncated = np.zeros(n_trials, dtype=bool)
        self._open = np.zeros(n_trials, dtype=bool)  # reset and not ended since
        self.steps = np.zeros(n_trials, dtype=np.int64)
        self.outcome = StepOutcome(
            states=np.zeros(n_trials, dtype=np.int64),
            rewards=np.zeros(n_trials),
            angle=np.zeros(n_trials),
            velocity=np.zeros(n_trials),
            at_target=np.zeros(n_trials, dtype=bool),
            terminal=self.terminated,  # the environment's terminated: one array
        )

    def close(self) -> None:
        """Close the vector env."""
        self._stepper.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def physics_state(self) -> np.ndarray:
        """Return a copy of every trial's last observation [n_trials, dim]."""
        return self.state.copy()

    def reset(self, initial=None) -> np.ndarray:
        """Reset every trial from ``initial`` (seeds [n_trials]; None: the evaluation
        seed); return the discrete states."""
        self.reset_trials(np.ones(self.n_trials, dtype=bool), initial)
        return self.outcome.states.copy()

    def reset_trials(self, mask, initial=None) -> None:
        """Reset the trials where ``mask`` [n_trials] is True, each from its seed in
        ``initial`` [k] (k = mask.sum(), in order; None: ``task.evaluation_seed``), and
        refill their rows of ``outcome`` (reward 0, terminal False); the others are
        untouched."""
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.n_trials,):
            raise ValueError(f"mask has shape {mask.shape}, need ({self.n_trials},)")
        rows = np.flatnonzero(mask)
        if initial is None:
            seeds = [self.cfg.evaluation_seed] * len(rows)
        else:
            initial = np.asarray(initial)
            if initial.shape != (len(rows),):
                raise ValueError(f"initial has shape {initial.shape}, need ({len(rows)},)")
            seeds = [int(s) for s in initial]
        self._reset_rows(mask, rows, seeds)
        out = self.outcome
        out.rewards[rows] = 0.0
        out.at_target[rows] = False
        self.terminated[rows] = False  # out.terminal
        self.truncated[rows] = False
        self._open[rows] = True
        self._observe()  # the other rows' states are unchanged: so are their values

    def _reset_rows(self, mask: np.ndarray, rows: np.ndarray, seeds: list[int]) -> None:
        """Reset the envs ``rows`` from ``seeds``, each alone (``make_vector_env``)."""
        self.state[rows] = self._stepper.reset_rows(mask, rows, seeds)[rows]
        self.steps[rows] = 0

    def step(self, actions: np.ndarray) -> StepOutcome:
        """Apply each trial's discrete action (int [n_trials]) for one environment step;
        return the outcome (arrays overwritten by the next call: copy what you keep).

        A trial stepped after its episode ended without a reset (the loop steps its
        finished trials so, and ignores them) is first reset from the evaluation seed:
        gymnasium steps no ended episode."""
        actions = np.asarray(actions)
        if not self._open.all():
            closed = np.flatnonzero(~self._open)
            self._reset_rows(~self._open, closed, [self.cfg.evaluation_seed] * len(closed))
            self._open[closed] = True
        if self._values is not None:
            env_actions = self._values[actions]
        elif self._start == 0 and actions.dtype == np.int64:
            env_actions = actions
        else:
            env_actions = actions.astype(np.int64) + self._start
        observation, reward, terminated, truncated, _ = self._stepper.step(env_actions)
        np.copyto(self.state, observation)
        self.steps += 1
        np.copyto(self.terminated, terminated)  # out.terminal
        np.copyto(self.truncated, truncated)
        self._open &= ~(self.terminated | self.truncated)
        out = self.outcome
        np.copyto(out.rewards, reward)
        self._check()
        if self.cfg.success == "terminated":
            np.copyto(out.at_target, self.terminated)
        else:
            np.copyto(out.at_target, ~self.terminated & (self.steps >= self.cfg.episode_steps))
        self._observe()
        return out

    def _observe(self) -> None:
        """Fill the discrete state and the metrics' angle of every trial from ``state``."""
        out = self.outcome
        self.domain.discretise(self.state, out=out.states)
        if self.cfg.angle_index is not None:
            np.copyto(out.angle, self.state[:, self.cfg.angle_index])

    def _check(self) -> None:
        """Refuse an observation that is not finite (or huge), and a reward outside the
        declared bounds (the agents' normalisation would be wrong).  (One reduction each
        while all is well: a NaN fails the comparison too.)"""
        if not np.abs(self.state).max() < MAX_ABS_STATE:
            ok = np.isfinite(self.state).all(axis=1)
            ok &= np.abs(self.state).max(axis=1) < MAX_ABS_STATE
            trial = int(np.flatnonzero(~ok)[0])
            detail = f"(observation {self.state[trial].tolist()})"
            raise SimulationDiverged(trial, int(self.steps[trial]), detail)
        rewards = self.outcome.rewards
        if rewards.min() < self.cfg.reward_low or rewards.max() > self.cfg.reward_high:
            outside = (rewards < self.cfg.reward_low) | (rewards > self.cfg.reward_high)
            trial = int(np.flatnonzero(outside)[0])
            raise ConfigError(
                f"task.reward_bounds={[self.cfg.reward_low, self.cfg.reward_high]}: "
                f"{self.cfg.id} returned reward {rewards[trial]!r} outside them (trial "
                f"{trial}, step {int(self.steps[trial])}); declare bounds that hold it"
            )
