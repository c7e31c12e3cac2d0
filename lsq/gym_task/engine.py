"""A gymnasium task's lockstep domain and engine: gymnasium's own vector env, the loop's resets.

``LockstepEngine(cfg, n_trials, threads=1)`` keeps the loop's engine contract
(``lsq.engine``; ``lsq.td.learn`` drives it) over ``gymnasium.make_vec(task.id,
n_trials)``: ``reset``, ``reset_trials`` (only the masked trials), ``step`` and ``outcome``
(``terminal``: the environment's ``terminated``).  The loop, not gymnasium, decides when
a trial resets, so the vector env runs with autoreset ``DISABLED`` and resets through
``reset(seed=[...], options={"reset_mask": mask})``.

Random streams: a trial is one environment with one random stream, as a plain loop over
one ``gymnasium.make(task.id)`` seeded once.  Its first reset is seeded: ``reset(seed=s)``,
``s`` one draw from the trial's INITIAL stream (``lsq.seeding``; ``GymDomain.
draw_initial``), which seeds the env's own ``np_random``; every later learning episode
starts from an unseeded ``reset()``, the next start from that same stream
(``draw_initial`` gives ``CONTINUE`` for a trial it has seeded).  A greedy evaluation
resets from ``task.evaluation_seed`` (``initial=None``): a fresh stream, as a fresh env's
``reset(seed=task.evaluation_seed)``, so every evaluation starts (and, in an environment
whose steps draw from ``np_random``, runs) alike; the trial's own stream is kept aside
and given back to its env (``set_attr("np_random", ...)``) at the trial's next
``CONTINUE`` reset, so its learning episodes are that plain loop whether or not
evaluations come between them.  Not a seed per episode: a seeded reset builds a new
Generator (a SeedSequence hashed, a PCG64 seeded: about 16 of the 20 us a CartPole-v1
reset costs), once per episode, and the masked reset's own cost comes on top
(docs/gymnasium.md, Cost).

Which vector env (``task.vectorization``): ``auto`` and ``sync`` take ``SyncVectorEnv``,
the single environments of ``gymnasium.make``, one per trial, stepped in turn: bitwise
the single env by construction.  Gymnasium's native vector envs (``vector_entry_point``:
CartPole-v1's ``CartPoleVectorEnv``; the phys2d ones, on jax) cannot leave the resets to
the loop: they autoreset on the next step (``NEXT_STEP`` only) and draw every env's
start from one stream shared by the batch, so a trial could neither keep its own stream
nor reset when the loop's episode ends.  ``vector_entry_point`` steps CartPoleVectorEnv
by hand instead (``CartPoleByHand``: a reset writes the single env's start, drawn from the
trial's own stream, into the trial's column, and no env is left armed for autoreset),
bitwise that vector env stepped so; it need not equal the single env in the last bit
(numpy's vectorised sine and cosine on arrays against the C library's on scalars; a step
agrees within 1e-12 from the same state, ``tests/test_gym_task.py``), which is why
``auto`` does not take it; any other native env is refused naming the key.

``GymDomain`` says what the loop needs to know: the declared reward bounds, the success
condition as the target (``at_target``: ``terminated``, or with ``task.success:
time_limit`` the step limit reached without terminating; a success is one such step),
the loop detector's options, the episode table's columns, and the starts
(``draw_initial``, above).

Equivalence: a trial's observations, rewards, ``terminated`` and ``truncated`` are
bitwise those of a plain loop over one ``gymnasium.make(task.id)``, ``reset(seed=s)``
once and ``reset()`` before each later learning episode, given the same actions, and
each greedy evaluation those of a fresh one reset with ``task.evaluation_seed``
(``tests/test_gym_task.py``): SyncVectorEnv steps exactly such environments, one per
trial, so a trial depends neither on the others nor on the chunk size.  ``threads`` is
accepted for the contract and unused.
"""

from __future__ import annotations

import numpy as np

from lsq.engine import MAX_ABS_STATE, SimulationDiverged, StepOutcome, check_chunk
from lsq.gym_task.config import GymTaskConfig
from lsq.gym_task.discretise import Discretiser, n_states
from lsq.metrics import GOAL_GREEDY_COLUMNS
from lsq.tabular import GoalDomain
from lsq.validation import ConfigError

SEED_RANGE = 2**63  # reset seeds drawn from [0, 2^63): any int gymnasium's np_random takes
CONTINUE = -1  # a reset "seed": the trial's next start from its own stream (reset())
FEW = 8  # a reset of at most this many trials discretises them one by one


class GymDomain(GoalDomain):
    """A gymnasium task for the loop: reward bounds, target (``GoalDomain``: the goal's
    columns and the metrics' options), start."""

    terminates = True
    greedy_columns = {**GOAL_GREEDY_COLUMNS, "greedy_steps": "steps"}

    def __init__(self, cfg: GymTaskConfig, n_trials: int):
        self.cfg = cfg
        self.n_trials = n_trials
        self.n_states = n_states(cfg)
        self.reward_bounds = (cfg.reward_low, cfg.reward_high)
        self.discretise = Discretiser(cfg)
        self._seeded: dict[int, np.random.Generator] = {}  # id -> the INITIAL streams drawn

    def draw_initial(self, rngs) -> np.ndarray:
        """Return the reset seeds [k] (int64) of the trials whose INITIAL Generators
        ``rngs`` are given: at a trial's first reset one draw from its Generator (the seed
        of its env's stream), ``CONTINUE`` after (its next start from that stream).

        (A trial is known by its Generator, held here, so no other can take its id.)"""
        seeds = []
        for rng in rngs:
            if self._seeded.get(id(rng)) is rng:
                seeds.append(CONTINUE)
            else:
                self._seeded[id(rng)] = rng
                seeds.append(int(rng.integers(SEED_RANGE)))
        return np.array(seeds, dtype=np.int64)


def make_vector_env(cfg: GymTaskConfig, n_trials: int):
    """Return the trials' vector env as a stepper (``reset_rows``, ``step``, ``env``).

    ``auto`` and ``sync``: the synchronous one, with autoreset DISABLED
    (``MaskedResets``); ``vector_entry_point``: CartPoleVectorEnv stepped by hand
    (``CartPoleByHand``), any other native one refused (module docstring)."""
    import gymnasium
    from gymnasium.vector import AutoresetMode

    if cfg.vectorization == "vector_entry_point":
        if gymnasium.spec(cfg.id).vector_entry_point is not None:
            native = gymnasium.make_vec(cfg.id, n_trials, vectorization_mode="vector_entry_point")
            if CartPoleByHand.fits(native):
                return CartPoleByHand(native, cfg.id)
            native.close()
        raise ConfigError(
            f"task.vectorization='vector_entry_point': {cfg.id} has no native vector env "
            "that can leave resets and streams to the trials; use auto or sync"
        )
    # copy=False: the engine copies each observation into its own state at once
    options = {"autoreset_mode": AutoresetMode.DISABLED, "copy": False}
    env = gymnasium.make_vec(cfg.id, n_trials, vectorization_mode="sync", vector_kwargs=options)
    return MaskedResets(env)


class MaskedResets:
    """SyncVectorEnv with autoreset DISABLED: each env resets alone through gymnasium's
    ``reset(seed=[...], options={"reset_mask": mask})``, seeded (a new stream) or not
    (the next start from the trial's own stream, its env's ``np_random``)."""

    def __init__(self, env):
        self.env = env
        n = env.num_envs
        self.streams: list = [None] * n  # each trial's own np_random, once seeded
        self.lent: set[int] = set()  # envs whose np_random is an evaluation's

    def reset_rows(
        self, mask: np.ndarray, rows: np.ndarray, seeds: list, own: bool = True
    ) -> np.ndarray:
        """Reset the envs ``rows`` (``mask``'s), each from its seed in ``seeds`` or, where
        None, from the trial's own stream; a seeded reset starts the trial's own stream
        if ``own``, else lends the env an evaluation's.  Return every env's observation
        (the vector env's own array: copy what you keep)."""
        rows = rows.tolist()
        give_back = []
        for row, seed in zip(rows, seeds, strict=True):
            if seed is None:
                if self.streams[row] is None:
                    raise ValueError(f"trial {row} has no stream yet: its first reset needs a seed")
                if row in self.lent:
                    give_back.append(row)
        if give_back:
            streams = list(self.env.get_attr("np_random"))
            for row in give_back:
                streams[row] = self.streams[row]
            self.env.set_attr("np_random", streams)
            self.lent.difference_update(give_back)
        if len(rows) == len(mask):
            observation, _ = self.env.reset(seed=list(seeds))
        else:
            full: list[int | None] = [None] * len(mask)
            for row, seed in zip(rows, seeds, strict=True):
                full[row] = seed
            observation, _ = self.env.reset(seed=full, options={"reset_mask": mask})
        seeded = [row for row, seed in zip(rows, seeds, strict=True) if seed is not None]
        if seeded and own:
            streams = self.env.get_attr("np_random")
            for row in seeded:
                self.streams[row] = streams[row]
            self.lent.difference_update(seeded)
        elif seeded:
            self.lent.update(seeded)
        return observation

    def step(self, actions):
        """Step every env (gymnasium's ``step``)."""
        return self.env.step(actions)

    def close(self) -> None:
        self.env.close()


class CartPoleByHand:
    """CartPoleVectorEnv stepped by hand (``task.vectorization: vector_entry_point``).

    It autoresets on the next step only and restarts every env from one shared stream,
    so the loop's resets are made by hand: a reset env's state is the one
    ``gymnasium.make(id).reset(...)`` draws (its float64 ``state``), seeded or from the
    trial's own stream (that env's ``np_random`` set to it), written into the vector
    env's column with its step count and done flag cleared, and no env is ever left done
    before a step (``prev_done`` cleared), so gymnasium's autoreset never fires.  The
    steps are the vector env's own (numpy on arrays: within 1e-12 of the single env's
    from the same state, not necessarily bitwise)."""

    def __init__(self, env, env_id: str):
        import gymnasium

        self.env = env
        self.vector = env.unwrapped
        self.single = gymnasium.make(env_id)
        self.vector.reset(seed=0)  # allocates the state, steps and done arrays
        self.streams: list = [None] * env.num_envs  # each trial's own np_random

    @staticmethod
    def fits(env) -> bool:
        """Return whether ``env`` is gymnasium's CartPoleVectorEnv."""
        from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv

        return isinstance(env.unwrapped, CartPoleVectorEnv)

    def reset_rows(
        self, mask: np.ndarray, rows: np.ndarray, seeds: list, own: bool = True
    ) -> np.ndarray:
        """Put the envs ``rows`` (``mask``'s) at the single env's starts (``MaskedResets.
        reset_rows``); return every env's observation (float32, as the vector env
        returns it)."""
        vector, single = self.vector, self.single
        for row, seed in zip(rows.tolist(), seeds, strict=True):
            if seed is None:
                if self.streams[row] is None:
                    raise ValueError(f"trial {row} has no stream yet: its first reset needs a seed")
                single.np_random = self.streams[row]
                single.reset()
            else:
                single.reset(seed=seed)
                if own:
                    self.streams[row] = single.np_random
            vector.state[:, row] = single.unwrapped.state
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
        check_chunk(n_trials, threads)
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
        self._flat_state = self.state.reshape(-1)  # a view
        # Per trial: terminated, truncated (its last step's), at_target (outcome's) and
        # ended (its episode ended, or it was never reset, and no reset since): the rows
        # of one array, so that a reset clears them in one operation.
        self._flags = np.zeros((4, n_trials), dtype=bool)
        self.terminated, self.truncated, at_target, self._ended = self._flags
        self._ended[...] = True
        self.steps = np.zeros(n_trials, dtype=np.int64)
        self.outcome = StepOutcome(
            states=np.zeros(n_trials, dtype=np.int64),
            rewards=np.zeros(n_trials),
            angle=np.zeros(n_trials),
            velocity=np.zeros(n_trials),
            at_target=at_target,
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
        """Reset every trial from ``initial`` (seeds [n_trials], or ``CONTINUE``; None:
        the evaluation seed); return the discrete states."""
        self.reset_trials(np.ones(self.n_trials, dtype=bool), initial)
        return self.outcome.states.copy()

    def reset_trials(self, mask, initial=None) -> None:
        """Reset the trials where ``mask`` [n_trials] is True, each from its entry in
        ``initial`` [k] (k = mask.sum(), in order): a seed (>= 0: ``reset(seed=...)``, a
        new stream for the trial) or ``CONTINUE`` (``reset()``: the next start from the
        trial's own stream); None: from ``task.evaluation_seed``, on a stream of the
        evaluation's own (module docstring).  Refill their rows of ``outcome`` (reward 0,
        terminal False); the others are untouched."""
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.n_trials,):
            raise ValueError(f"mask has shape {mask.shape}, need ({self.n_trials},)")
        rows = mask.nonzero()[0]
        if initial is None:
            self._reset_rows(mask, rows, [self.cfg.evaluation_seed] * len(rows), own=False)
        else:
            initial = np.asarray(initial)
            if initial.shape != (len(rows),):
                raise ValueError(f"initial has shape {initial.shape}, need ({len(rows)},)")
            seeds = initial.tolist()
            for k, seed in enumerate(seeds):
                if seed == CONTINUE:
                    seeds[k] = None
                elif seed < 0:
                    raise ValueError(f"initial {initial.tolist()}: seeds >= 0 or CONTINUE")
            self._reset_rows(mask, rows, seeds, own=True)
        self.outcome.rewards[rows] = 0.0
        self._flags[:, rows] = False  # terminated (out.terminal), truncated, at_target, ended
        self._observe(rows)

    def _reset_rows(self, mask: np.ndarray, rows: np.ndarray, seeds: list, own: bool) -> None:
        """Reset the envs ``rows``, each alone (``MaskedResets.reset_rows``).  (Every row of
        the observation is copied: the others' are their last step's, already in
        ``state``.)"""
        np.copyto(self.state, self._stepper.reset_rows(mask, rows, seeds, own))
        self.steps[rows] = 0

    def step(self, actions: np.ndarray) -> StepOutcome:
        """Apply each trial's discrete action (int [n_trials]) for one environment step;
        return the outcome (arrays overwritten by the next call: copy what you keep).

        A trial stepped after its episode ended without a reset (the loop steps its
        finished trials so, and ignores them) is first reset from the evaluation seed:
        gymnasium steps no ended episode."""
        actions = np.asarray(actions)
        if self._ended.any():
            closed = self._ended.nonzero()[0]
            seeds = [self.cfg.evaluation_seed] * len(closed)
            self._reset_rows(self._ended.copy(), closed, seeds, own=False)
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
        np.logical_or(self.terminated, self.truncated, out=self._ended)
        out = self.outcome
        np.copyto(out.rewards, reward)
        self._check()
        if self.cfg.success == "terminated":
            np.copyto(out.at_target, self.terminated)
        else:  # the step limit reached and not terminated (on booleans a > b: a and not b)
            np.greater_equal(self.steps, self.cfg.episode_steps, out=out.at_target)
            np.greater(out.at_target, self.terminated, out=out.at_target)
        self._observe()
        return out

    def _observe(self, rows: np.ndarray | None = None) -> None:
        """Fill the discrete state and the metrics' angle of ``rows`` (None: every trial)
        from ``state``; a few rows (a reset's) without array operations per variable."""
        out = self.outcome
        if rows is None or len(rows) > FEW:
            self.domain.discretise(self.state, out=out.states)
            if self.cfg.angle_index is not None:
                np.copyto(out.angle, self.state[:, self.cfg.angle_index])
            return
        values = self.state[rows]
        out.states[rows] = self.domain.discretise.few(values.tolist())
        if self.cfg.angle_index is not None:
            out.angle[rows] = values[:, self.cfg.angle_index]

    def _check(self) -> None:
        """Refuse an observation that is not finite (or huge), and a reward outside the
        declared bounds (the agents' normalisation would be wrong).  While all is well
        this is three reductions: the observations' sum of squares below MAX_ABS_STATE**2
        (then every one is below MAX_ABS_STATE; NaN, infinity and overflow fail it, and
        a failure is looked at value by value), the rewards' least and greatest."""
        flat = self._flat_state
        if not np.dot(flat, flat) < MAX_ABS_STATE**2 and not (
            np.abs(self.state).max() < MAX_ABS_STATE
        ):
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
