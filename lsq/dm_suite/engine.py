"""A dm_control suite task's lockstep domain and engine: the suite's own environments, one
per trial, stepped in turn.

``LockstepEngine(cfg, n_trials, threads=1)`` keeps the loop's engine contract
(``lsq.engine``; ``lsq.td.learn`` drives it) over ``n_trials`` environments of
``dm_control.suite.load(task.domain, task.task)``, one per trial: ``reset``,
``reset_trials`` (only the masked trials, each from its own seed), ``step`` and
``outcome``.  Each step calls every trial's ``env.step`` with its discrete action's
declared value, then reads the declared observation components, the reward and the
step type from the ``TimeStep`` the suite returns; the discretisation, the target flag
and the checks are vectorised over the trials.

Starts: a reset of a trial reseeds its environment's task (``env.task.random.seed(s)``,
the ``RandomState`` that ``suite.load(..., task_kwargs={"random": s})`` would create, so
bitwise the same stream) and calls the suite's ``env.reset()``; ``DmSuiteDomain.
draw_initial(rngs)`` draws each trial's seed ``s`` from its own Generator (its INITIAL
stream, ``lsq.seeding``), one per episode; ``initial=None`` resets from
``task.evaluation_seed`` (the greedy evaluations' start).  An environment is loaded once
per trial (the suite's model compiled, about 80 ms for the pendulum), not once per
episode.

Episodes: the suite ends one at its time limit (a ``LAST`` step with discount 1) or where
its task's ``get_termination`` says so (a ``LAST`` step before the limit: the loop's
terminal state, ``outcome.terminal``; only for a task that overrides ``base.Task``'s,
``terminates``).  The loop ends an episode at ``task.episode_steps`` (at most the suite's
limit) and resets the trial; a trial the loop steps after its episode ended without a
reset (finished trials wait, stepped and ignored) is first reset from the evaluation
seed, as the suite's own next ``step`` would reset it.

Equivalence: each episode of a trial is ``suite.load(domain, task, task_kwargs={"random":
s})``, reset and stepped with the same actions: physics states and observations bitwise,
rewards and step types equal (``tests/test_dm_suite.py``); each trial has its own
environment and seed stream, so a trial depends neither on the others nor on the chunk
size.  ``threads`` is accepted for the contract and unused.
"""

from __future__ import annotations

import numpy as np
from dm_control import suite
from dm_control.rl.control import PhysicsError
from dm_env import StepType

from lsq.dm_suite.config import SEED_RANGE, DmSuiteTaskConfig, task_spec
from lsq.dm_suite.discretise import Discretiser, n_states
from lsq.engine import MAX_ABS_STATE, SimulationDiverged, StepOutcome, check_chunk
from lsq.metrics import GOAL_GREEDY_COLUMNS
from lsq.tabular import GoalDomain
from lsq.validation import ConfigError

LAST = StepType.LAST


class DmSuiteDomain(GoalDomain):
    """A suite task for the loop: reward bounds, target (``GoalDomain``: the goal's
    columns and the metrics' options), start."""

    def __init__(self, cfg: DmSuiteTaskConfig, n_trials: int):
        self.cfg = cfg
        self.n_trials = n_trials
        self.n_states = n_states(cfg)
        self.reward_bounds = (cfg.reward_low, cfg.reward_high)
        self.discretise = Discretiser(cfg)
        # episodes end early only where the task has a termination of its own
        self.terminates = task_spec(cfg.domain, cfg.task)["terminates"]
        self.greedy_columns = dict(GOAL_GREEDY_COLUMNS)
        if self.terminates:
            self.greedy_columns["greedy_steps"] = "steps"

    def draw_initial(self, rngs) -> np.ndarray:
        """Return the reset seeds [k] (int64, in [0, 2^32)) of the trials whose Generators
        ``rngs`` are given, one draw from each."""
        return np.array([rng.integers(SEED_RANGE) for rng in rngs], dtype=np.int64)


def load(cfg: DmSuiteTaskConfig, seed: int = 0):
    """Return the suite's own environment of the task, its task seeded with ``seed``."""
    return suite.load(cfg.domain, cfg.task, task_kwargs={"random": int(seed)})


class LockstepEngine:
    """Steps ``n_trials`` trials of a suite task in lockstep (module docstring).

    ``envs`` are the trials' environments; ``values`` the [n_trials, m] array of every
    trial's declared observation components after its last step (or reset); ``last``
    whether that step was the suite's ``LAST`` (its time limit or a termination);
    ``steps`` counts each trial's steps since its reset.
    """

    def __init__(self, cfg: DmSuiteTaskConfig, n_trials: int, *, threads: int = 1):
        check_chunk(n_trials, threads)
        self.cfg = cfg
        self.domain = DmSuiteDomain(cfg, n_trials)
        self.n_trials = n_trials
        self.threads = threads
        self.n_states = self.domain.n_states
        self.n_actions = len(cfg.action_values)
        self.control_period = cfg.control_period
        limit = task_spec(cfg.domain, cfg.task)["step_limit"]
        self.step_limit = np.inf if limit is None else limit  # the suite's (steps)
        self.envs = [load(cfg, cfg.evaluation_seed) for _ in range(n_trials)]
        # one array per discrete action, handed to env.step as it is
        self._actions = [np.array(v) for v in cfg.action_values]
        self._reads = [(c["key"], c["index"]) for c in cfg.components]
        self._flat_reads = [(c["key"], c["flat"]) for c in cfg.components]
        self.values = np.zeros((n_trials, len(self._reads)))
        self.last = np.zeros(n_trials, dtype=bool)
        self._open = np.zeros(n_trials, dtype=bool)  # reset and not ended since
        self.steps = np.zeros(n_trials, dtype=np.int64)
        self.outcome = StepOutcome.zeros(n_trials, target=True, terminal=self.domain.terminates)

    def close(self) -> None:
        """Close the environments."""
        for env in self.envs:
            env.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def physics_state(self) -> np.ndarray:
        """Return every trial's physics state [n_trials, nq + nv + na] (the suite's
        ``physics.get_state()``)."""
        return np.stack([env.physics.get_state() for env in self.envs])

    def reset(self, initial=None) -> np.ndarray:
        """Reset every trial from ``initial`` (seeds [n_trials]; None: the evaluation
        seed); return the discrete states."""
        self.reset_trials(np.ones(self.n_trials, dtype=bool), initial)
        return self.outcome.states.copy()

    def reset_trials(self, mask, initial=None) -> None:
        """Reset the trials where ``mask`` [n_trials] is True, each from its seed in
        ``initial`` [k] (k = mask.sum(), in order; None: ``task.evaluation_seed``), and
        refill their rows of ``outcome`` (reward 0, not at the target, not terminal);
        the others are untouched."""
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.n_trials,):
            raise ValueError(f"mask has shape {mask.shape}, need ({self.n_trials},)")
        rows = np.flatnonzero(mask)
        if initial is None:
            initial = np.full(len(rows), self.cfg.evaluation_seed)
        initial = np.asarray(initial)
        if initial.shape != (len(rows),):
            raise ValueError(f"initial has shape {initial.shape}, need ({len(rows)},)")
        self._reset_rows(rows, [int(s) for s in initial])
        out = self.outcome
        out.rewards[rows] = 0.0
        out.at_target[rows] = False
        if out.terminal is not None:
            out.terminal[rows] = False
        self._check_values(rows)
        out.states[rows] = self.domain.discretise(self.values[rows])

    def _reset_rows(self, rows: np.ndarray, seeds: list[int]) -> None:
        """Reseed and reset the environments of ``rows``, each from its seed."""
        values = self.values
        for i, seed in zip(rows, seeds, strict=True):
            env = self.envs[i]
            env.task.random.seed(seed)
            observation = env.reset().observation
            for j, (key, index) in enumerate(self._reads):
                values[i, j] = observation[key][index]
        self.last[rows] = False
        self._open[rows] = True
        self.steps[rows] = 0

    def step(self, actions: np.ndarray) -> StepOutcome:
        """Apply each trial's discrete action (int [n_trials]) for one control step of the
        suite; return the outcome (arrays overwritten by the next call: copy what you keep)."""
        if not self._open.all():
            closed = np.flatnonzero(~self._open)
            self._reset_rows(closed, [self.cfg.evaluation_seed] * len(closed))
        out, values, last, reads = self.outcome, self.values, self.last, self._flat_reads
        rewards = out.rewards
        chosen = [self._actions[a] for a in np.asarray(actions).tolist()]
        # what each step returns, gathered in lists and written once (the hot loop)
        reward_list, last_list, read = [], [], []
        for i, (env, action) in enumerate(zip(self.envs, chosen, strict=True)):
            try:
                timestep = env.step(action)
            except PhysicsError as error:
                raise SimulationDiverged(i, int(self.steps[i]) + 1, f"({error})") from None
            reward_list.append(timestep.reward)
            last_list.append(timestep.step_type is LAST)
            observation = timestep.observation
            read += [observation[key].item(flat) for key, flat in reads]
        rewards[...] = reward_list
        last[...] = last_list
        values.flat[...] = read
        self.steps += 1
        self._open &= ~last
        if out.terminal is not None:
            np.logical_and(last, self.steps < self.step_limit, out=out.terminal)
        self._check_values(slice(None))
        self._check_rewards()
        np.greater_equal(rewards, self.cfg.success_reward, out=out.at_target)
        self.domain.discretise(values, out=out.states)
        return out

    def _check_values(self, rows) -> None:
        """Refuse an observed component that is not finite (or huge)."""
        values = self.values[rows]
        if np.abs(values).max() < MAX_ABS_STATE:  # False for NaN too
            return
        ok = np.isfinite(values).all(axis=1) & (np.abs(values).max(axis=1) < MAX_ABS_STATE)
        if not ok.all():
            k = int(np.flatnonzero(~ok)[0])
            trial = int(np.arange(self.n_trials)[rows][k])
            names = [c["name"] for c in self.cfg.components]
            detail = f"(observed {dict(zip(names, values[k].tolist(), strict=True))})"
            raise SimulationDiverged(trial, int(self.steps[trial]), detail)

    def _check_rewards(self) -> None:
        """Refuse a reward outside the declared bounds (the agents' normalisation would be
        wrong)."""
        rewards = self.outcome.rewards
        if rewards.min() >= self.cfg.reward_low and rewards.max() <= self.cfg.reward_high:
            return
        outside = ~((rewards >= self.cfg.reward_low) & (rewards <= self.cfg.reward_high))
        if outside.any():
            trial = int(np.flatnonzero(outside)[0])
            raise ConfigError(
                f"task.reward_bounds={[self.cfg.reward_low, self.cfg.reward_high]}: "
                f"{self.cfg.domain} {self.cfg.task} returned reward {rewards[trial]!r} "
                f"outside them (trial {trial}, step {int(self.steps[trial])}); declare "
                "bounds that hold it"
            )
