"""The learning protocol, every trial of a chunk in lockstep (docs/methods.md section 3).

One loop for every lockstep domain (``lsq.engine.DOMAINS``: the giant swing, dm_control's
acrobot, ...; the engine contract is that of ``lsq.engine.LockstepEngine``): the engine
comes from the task's name, and the domain says which metrics it has
(``dropped_columns``, ``greedy_columns``, ``metric_options``), the bounds of one step's
reward on the task's own scale (``reward_bounds``, for the agents' Q bounds) and whether
its episodes can end early (``terminates``).

Episodes: each trial runs ``task.episodes`` episodes, each from the domain's start
(hanging still; the acrobot's ``initial_state=random``: the suite's uniform angles,
drawn from the trial's INITIAL stream).  An episode ends at a terminal state
(``outcome.terminal``, e.g. a goal) or after ``task.episode_steps`` control steps,
whichever comes first, so the trials' episodes have lengths of their own: each trial
resets on its own (``engine.reset_trials``) and goes on with its next episode while the
others continue theirs; a trial that has finished its episodes is stepped with action 0
and ignored (no learning, no metrics) until the chunk's last trial is done.  In the
first ``task.random_episodes`` episodes the robot acts uniformly at random and the agent
learns from it; afterwards the agent chooses.  The agent learns from every transition,
the last of an episode included: the TD target at a terminal state is the reward alone
(its value is 0), at the step limit it bootstraps from the state reached (a time-out is
not a terminal state).  For a domain with ``terminates`` the table has a ``steps``
column, the episode's length.

Stacking: ``run_chunks`` runs the chunks of one task config in one engine, each trial
with its own agent config: those that differ at most in numeric parameters (alpha,
gamma, ...: ``lsq.td.agents.PER_TRIAL``; LS-Q's readings as well, one
``LSQReadings``) share one agent, those of other classes or options (epsilon-greedy
beside UCB-Q) one ``StackedAgents``, so a
sensitivity grid's problems or an experiment's conditions share one simulation (fewer,
larger MuJoCo rollouts and NumPy calls per step); task configs that differ only in the
fields a task declares as its ``state_fields`` (Acrobot-v1's bins) share one too, each
trial on its own tabular state (``physics_key``); each chunk's table equals the one it
gets alone.

Greedy evaluation (``task.greedy_evaluations`` = n > 0): after n evenly spaced episodes,
the last of them the last episode (``task.evaluated_after``), the trial runs one more
episode from the domain's default start with the agent's policy without exploration
(``agent.greedy``) and no learning, ending as any episode does; its metrics fill that
episode's ``greedy_*`` columns (NaN on the others).  Each trial evaluates when its own
episode ends, while the others go on learning.  It tells what the agent has learned
apart from how it explores: the stagnant-loop detector sees an epsilon-greedy agent's
random actions as breaks in its loop, a greedy episode shows whether the loop is there.
Its tie-breaking uniforms come from the trial's EVALUATION stream, so the learning
episodes are the same with or without evaluation.

Random numbers, per trial (``lsq.seeding``): the random episodes' actions come from the
trial's TASK stream (``episode_steps`` of them drawn at the episode's start), so every
agent sees the same random episodes on the same trial; the agent's own choices come from
its AGENT stream, the starts from its INITIAL stream (``domain.draw_initial`` of the
trials being reset).  The agent, its uniforms (``lsq.td.agents.UniformBlocks``) and the
metrics advance only the trials that take a step, so none of these depends on the other
trials of the chunk.  While every trial is in the same phase (the giant swing's trials
always are: its episodes end by the clock only) they work on whole rows, as fast as
trials that all reset together.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from tqdm import tqdm

from lsq.engine import LockstepEngine, SimulationDiverged, open_engine, state_offsets
from lsq.metrics import EpisodeAccumulator, EpisodeMetrics
from lsq.seeding import AGENT, EVALUATION, INITIAL, TASK, stream
from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.engine import GiantSwingDomain
from lsq.td.agents import UNIFORM_BLOCK, UniformBlocks, make_agent
from lsq.td.config import QLearningConfig

# The giant swing's greedy evaluation columns and the episode metric each holds (NaN: not
# evaluated); each domain has its own (``greedy_columns``).
GREEDY_COLUMNS = GiantSwingDomain.greedy_columns


@dataclass
class ChunkResult:
    """What ``simulate`` returns: the per-episode table and the recorded trajectories."""

    episodes: pd.DataFrame  # one row per (trial, episode)
    trajectories: pd.DataFrame | None  # one row per (recorded trial, episode, step), or None


def run_chunk(
    task: GiantSwingTaskConfig,
    agent: QLearningConfig,
    seeds: list[np.random.SeedSequence],
    trial_ids: list[int],
    *,
    threads: int = 1,
    progress: bool = False,
) -> pd.DataFrame:
    """Return one row per (trial, episode) of ``agent`` learning ``task`` (see ``simulate``)."""
    return simulate(task, agent, seeds, trial_ids, threads=threads, progress=progress).episodes


def run_chunks(
    items: list[tuple], *, threads: int = 1, progress: bool = False
) -> list[pd.DataFrame]:
    """Return ``run_chunk(*item)`` for every item (task, agent, seeds, trial_ids), in order.

    Items with equal task configs run stacked in one engine, one agent config per trial,
    whatever their agents (``lsq.td.agents.StackedAgents``); so do items whose task
    configs differ only in their ``state_fields`` (``physics_key``), each trial on its own
    config's tabular state (the engine's ``variants``).
    """
    results = run_chunks_recorded(items, threads=threads, progress=progress, record_last=False)
    return [result.episodes for result in results]


def run_chunks_recorded(
    items: list[tuple], *, threads: int = 1, progress: bool = False, record_last: bool = True
) -> list[ChunkResult]:
    """``run_chunks``, each item's result a ``ChunkResult``; with ``record_last``, its
    ``trajectories`` hold the last learning episode of every one of its trials, step by
    step (the rows a re-simulation of those trials alone records: ``simulate``)."""
    groups: dict[str, list[int]] = {}
    for i, (task, _, seeds, trial_ids) in enumerate(items):
        if len(seeds) != len(trial_ids):
            raise ValueError(f"{len(seeds)} seeds but {len(trial_ids)} trial ids")
        groups.setdefault(physics_key(task), []).append(i)
    results: list[ChunkResult | None] = [None] * len(items)
    for members in groups.values():
        # the state variants of one physics, each variant's trials together
        members = sorted(members, key=lambda i: repr(items[i][0]))
        agents, seeds, trial_ids, sizes = [], [], [], []
        for i in members:
            _, agent, seeds_i, ids = items[i]
            agents += [agent] * len(ids)
            seeds += seeds_i
            trial_ids += list(ids)
            sizes.append(len(ids))
        task = items[members[0]][0]
        variants = state_variants([items[i][0] for i in members], sizes)
        engine = None
        if len(variants) > 1:
            engine = open_engine(task, len(seeds), threads=threads, variants=variants)
        result = simulate(
            task, agents, seeds, trial_ids, threads=threads, progress=progress,
            record_rows=range(len(trial_ids)) if record_last else (),
            record_episodes=[task.episodes - 1] if record_last else (),
            engine=engine,
        )  # fmt: skip
        starts = np.cumsum([0, *sizes])
        for i, start, stop in zip(members, starts[:-1], starts[1:], strict=True):
            episodes = result.episodes.iloc[start * task.episodes : stop * task.episodes]
            motion = None
            if record_last:
                mine = result.trajectories["row"].between(start, stop - 1)
                motion = result.trajectories[mine].drop(columns="row").reset_index(drop=True)
            results[i] = ChunkResult(episodes.reset_index(drop=True), motion)
    return results


def physics_key(task) -> str:
    """Return what decides the engine of a task config: all of it, less the fields that
    change only its tabular state (a task config's ``state_fields``, declared by the task
    packages whose engine takes ``variants``), so that a task's state variants share one."""
    fields = getattr(type(task), "state_fields", ())
    if not fields:
        return repr(task)
    kept = {k: v for k, v in dataclasses.asdict(task).items() if k not in fields}
    return f"{type(task).__qualname__}{kept!r}"


def state_variants(tasks: list, sizes: list[int]) -> list[tuple]:
    """Return (task config, trials) of each run of equal configs in ``tasks`` (one per
    chunk, its ``sizes`` trials): the groups of trials an engine's ``variants`` take."""
    variants: list[tuple] = []
    for task, size in zip(tasks, sizes, strict=True):
        if variants and repr(variants[-1][0]) == repr(task):
            variants[-1] = (task, variants[-1][1] + size)
        else:
            variants.append((task, size))
    return variants


def simulate(
    task: GiantSwingTaskConfig,
    agent: QLearningConfig | Sequence[QLearningConfig],
    seeds: list[np.random.SeedSequence],
    trial_ids: list[int],
    *,
    threads: int = 1,
    progress: bool = False,
    record_trials: Sequence[int] = (),
    record_episodes: Sequence[int] = (),
    record_rows: Sequence[int] = (),
    engine: LockstepEngine | None = None,
) -> ChunkResult:
    """Return the per-episode table and, for ``record_trials`` (global ids) x
    ``record_episodes`` (0-based), their step-by-step trajectories.

    ``record_rows``: the trials to record by their position in the chunk instead (for
    stacked chunks, whose trial ids repeat); their trajectories then carry a ``row``
    column, that position.

    ``task``: a lockstep domain's task config (``lsq.engine.DOMAINS``).
    ``agent``: one config for every trial, or one per trial (see ``lsq.td.agents``).
    ``engine``: an open engine of ``len(seeds)`` trials to run instead of
    ``open_engine(task, ...)`` (closed at the end).
    The table holds each trial's ``task.episodes`` episodes in turn, trials in the order of
    ``trial_ids`` (which may repeat when chunks are stacked).  Table columns: trial,
    episode (0-based), random (a random-action episode), steps (only for a domain whose
    episodes end early, ``terminates``: the episode's length), reward (total in the
    episode), q_change (mean |delta Q[s,a]| per step), and the episode metrics of
    ``lsq.metrics`` (defined there): rotations (= forward_rotations +
    backward_rotations), max_amplitude (rad, in [0, pi]), first_swing_step (-1 if none),
    stagnant, giant_swing (a sustained one-way giant swing over the last quarter of the
    episode), loop_period, loop_match, less the domain's ``dropped_columns`` and plus its
    target metrics (the acrobot: success, longest_at_target, first_target_step); then the
    domain's ``greedy_columns`` (float, NaN where there was none; the giant swing's are
    ``GREEDY_COLUMNS``).
    Trajectory columns: trial, episode, step (0 is the reset state, action -1), time,
    state, action (the one that led to this row), reward, bar_angle, bar_velocity (the
    domain's metric angle and its rate), qpos_<joint>, qvel_<joint>.
    """
    if len(seeds) != len(trial_ids):
        raise ValueError(f"{len(seeds)} seeds but {len(trial_ids)} trial ids")
    if record_trials and len(set(trial_ids)) < len(trial_ids):
        raise ValueError("record_trials needs distinct trial ids (not stacked chunks)")
    if record_trials and len(record_rows):
        raise ValueError("name the trials to record by record_trials or record_rows, not both")
    unknown = sorted(set(record_trials) - set(trial_ids))
    if unknown:
        raise ValueError(f"record_trials {unknown} are not in this chunk's trials")
    outside = sorted(set(record_rows) - set(range(len(trial_ids))))
    if outside:
        raise ValueError(f"record_rows {outside} are not rows of this chunk of {len(trial_ids)}")
    rows = list(record_rows) or [trial_ids.index(t) for t in record_trials]
    recorder = TrajectoryRecorder(
        rows, trial_ids, set(record_episodes), with_row=bool(len(record_rows))
    )
    if engine is None:
        engine = open_engine(task, len(seeds), threads=threads)
    with engine:
        run = Lockstep(task, agent, seeds, trial_ids, engine, recorder)
        bar = tqdm(total=task.episodes, disable=not progress, file=sys.stderr, unit="episode")
        run.start_episodes(np.ones(run.n_trials, dtype=bool))
        while run.step():
            bar.update(int(run.episode.min()) - bar.n)
        bar.update(task.episodes - bar.n)
        bar.close()
    return ChunkResult(run.table(), recorder.table())


# What a trial is doing (Lockstep.phase).
LEARNING, EVALUATING, FINISHED = 0, 1, 2


class Lockstep:
    """The protocol of every trial of a chunk, each in its own episode (module docstring).

    Per trial: its ``episode`` (the one it learns in, or the one its greedy evaluation
    follows; ``task.episodes`` once finished), its ``phase`` and its step ``t`` in the
    current episode.  ``step()`` advances every trial one control step and starts the
    next phase of those whose episode ended; while every trial is in the same phase the
    agent, the uniforms and the metrics work on whole rows (``rows=None``).
    """

    def __init__(self, task, agent, seeds, trial_ids, engine: LockstepEngine, recorder):
        self.task, self.engine, self.recorder = task, engine, recorder
        self.seeds, self.trial_ids = seeds, trial_ids
        n = self.n_trials = len(seeds)
        if engine.n_trials != n:
            raise ValueError(f"the engine has {engine.n_trials} trials, the chunk {n}")
        self.domain = engine.domain
        self.terminates = getattr(self.domain, "terminates", False)
        self.protocol_rngs = [stream(seq, TASK) for seq in seeds]
        self.initial_rngs = [stream(seq, INITIAL) for seq in seeds]
        self.ties = UniformBlocks([stream(seq, EVALUATION) for seq in seeds], 1, UNIFORM_BLOCK)
        self.policy = make_agent(
            agent, n, engine.n_states, engine.n_actions, self.domain.reward_bounds,
            [stream(seq, AGENT) for seq in seeds],
        )  # fmt: skip
        self.metrics = EpisodeAccumulator(n, engine.n_actions, **self.domain.metric_options())
        self.episode = np.zeros(n, dtype=np.int64)
        self.phase = np.full(n, LEARNING, dtype=np.int8)
        self.t = np.zeros(n, dtype=np.int64)
        self.random = np.zeros(n, dtype=bool)  # the learning episode is a random one
        self.random_actions = np.zeros((n, task.episode_steps), dtype=np.int64)
        self.s = np.zeros(n, dtype=np.int64)
        self.rows = np.arange(n)
        # The table's columns, row trial * episodes + episode (allocated at the first write).
        self.columns: dict[str, np.ndarray] = {}
        size = n * task.episodes
        self.greedy = {name: np.full(size, np.nan) for name in self.domain.greedy_columns}

    def start_episodes(self, mask: np.ndarray) -> None:
        """Start the learning episode ``self.episode`` of the trials ``mask``: its random
        actions (if a random one) from the TASK stream, its start from the INITIAL one."""
        rows = self.rows[mask]
        self.random[rows] = self.episode[rows] < self.task.random_episodes
        for i in rows[self.random[rows]]:
            self.random_actions[i] = self.protocol_rngs[i].integers(
                self.engine.n_actions, size=self.task.episode_steps
            )
        initial = self.domain.draw_initial([self.initial_rngs[i] for i in rows])
        self.reset(mask, initial)
        self.phase[rows] = LEARNING
        self.recorder.start(self.engine, rows, self.episode, self.s)

    def start_evaluations(self, mask: np.ndarray) -> None:
        """Start the greedy evaluation of the trials ``mask``, from the default start."""
        self.reset(mask, None)
        self.phase[mask] = EVALUATING

    def reset(self, mask: np.ndarray, initial) -> None:
        """Put the trials ``mask`` at their start (all at once: ``engine.reset``)."""
        engine, outcome = self.engine, self.engine.outcome
        if mask.all():
            self.s = engine.reset(initial)
            self.metrics.reset(outcome.angle)
        else:
            engine.reset_trials(mask, initial)
            self.s[mask] = outcome.states[mask]
            self.metrics.reset(outcome.angle[mask], mask)
        self.t[mask] = 0

    def step(self) -> bool:
        """Take one control step of every trial; return whether any trial is unfinished."""
        learning, evaluating = self.phase == LEARNING, self.phase == EVALUATING
        active = learning | evaluating
        s, a = self.s, np.zeros(self.n_trials, dtype=np.int64)  # finished trials: action 0
        drawn = learning & self.random
        if drawn.any():
            a[drawn] = self.random_actions[drawn, self.t[drawn]]
        choosing = learning & ~self.random
        if choosing.any():
            rows = subset_rows(choosing)
            a[choosing] = self.policy.act(pick(s, rows), rows)
        if evaluating.any():
            rows = subset_rows(evaluating)
            u = self.ties.next(rows)[:, 0]
            a[evaluating] = self.policy.greedy(pick(s, rows), u, rows)
        try:
            outcome = self.engine.step(a)
        except SimulationDiverged as error:
            raise self.diverged(error) from error
        s_next = outcome.states.copy()
        terminal = outcome.terminal
        q_change = None
        if learning.any():
            rows = subset_rows(learning)
            q_change = self.policy.update(
                pick(s, rows), pick(a, rows), pick(outcome.rewards, rows),
                pick(s_next, rows), rows, None if terminal is None else pick(terminal, rows),
            )  # fmt: skip
            if rows is not None:  # the metrics take the active trials' (0: greedy ones)
                q_change, learned = np.zeros(self.n_trials), q_change
                q_change[rows] = learned
        self._observe(active, s, a, outcome, q_change)
        self.s = s_next
        self.t[active] += 1
        self.recorder.observe(self.engine, self.t, s_next, a, outcome)
        ended = active & (self.t == self.task.episode_steps)
        if terminal is not None:
            ended |= active & terminal
        if ended.any():
            self.end(ended & learning, ended & evaluating)
        return bool((self.phase != FINISHED).any())

    def _observe(self, active, s, a, outcome, q_change) -> None:
        """Record the step in the episode metrics of the ``active`` trials."""
        rows = subset_rows(active)
        at_target = None if outcome.at_target is None else pick(outcome.at_target, rows)
        self.metrics.update(
            pick(s, rows), pick(a, rows), pick(outcome.rewards, rows),
            pick(outcome.angle, rows), None if q_change is None else pick(q_change, rows),
            at_target, rows,
        )  # fmt: skip

    def end(self, learned: np.ndarray, evaluated: np.ndarray) -> None:
        """Close the episodes that ended: the learning ones' rows (then their greedy
        evaluation or next episode), the greedy ones' columns (then the next episode)."""
        following = np.zeros(self.n_trials, dtype=bool)
        if learned.any():
            rows = self.rows[learned]
            self.write_row(rows, self.metrics.result(rows))
            self.recorder.end(rows)
            evaluate = np.array([self.task.evaluated_after(int(e)) for e in self.episode[rows]])
            to_evaluate = np.zeros(self.n_trials, dtype=bool)
            to_evaluate[rows[evaluate]] = True
            if to_evaluate.any():
                self.start_evaluations(to_evaluate)
            following[rows[~evaluate]] = True
        if evaluated.any():
            rows = self.rows[evaluated]
            values = greedy_values(self.metrics.result(rows), self.domain.greedy_columns)
            at = rows * self.task.episodes + self.episode[rows]
            for name, column in values.items():
                self.greedy[name][at] = column
            following[rows] = True
        if following.any():
            self.episode[following] += 1
            done = following & (self.episode >= self.task.episodes)
            self.phase[done] = FINISHED
            if (following & ~done).any():
                self.start_episodes(following & ~done)

    def write_row(self, rows: np.ndarray, metrics: EpisodeMetrics) -> None:
        """Write the table rows of the learning episodes of ``rows`` that just ended."""
        trial_ids = [self.trial_ids[i] for i in rows]
        columns = episode_row(
            metrics, trial_ids, self.episode[rows], self.random[rows],
            self.domain.dropped_columns, self.terminates,
        )  # fmt: skip
        at = rows * self.task.episodes + self.episode[rows]
        for name, values in columns.items():
            if name not in self.columns:
                self.columns[name] = np.zeros(self.n_trials * self.task.episodes, values.dtype)
            self.columns[name][at] = values

    def table(self) -> pd.DataFrame:
        """Return the per-episode table, each trial's episodes in turn."""
        return pd.DataFrame({**self.columns, **self.greedy})

    def diverged(self, error: SimulationDiverged) -> SimulationDiverged:
        """Return the engine's error re-addressed to the trial's id, seed and episode."""
        episode = int(self.episode[error.trial])
        if self.phase[error.trial] == EVALUATING:
            where = f"the greedy evaluation after episode {episode}"
        else:
            where = f"episode {episode}"
        return diverged(error, self.seeds, self.trial_ids, where)


def subset_rows(mask: np.ndarray) -> np.ndarray | None:
    """Return the trial indices of ``mask``, or None if it holds every trial (whole rows)."""
    return None if mask.all() else np.flatnonzero(mask)


def pick(values: np.ndarray, rows: np.ndarray | None) -> np.ndarray:
    """Return ``values`` of the trials ``rows`` (None: all of them, as is)."""
    return values if rows is None else values[rows]


def greedy_values(greedy: EpisodeMetrics, columns: dict[str, str]) -> dict[str, np.ndarray]:
    """Return the ``greedy_*`` columns (name -> metric, ``steps`` included) of the greedy
    episodes ``greedy``, as floats."""
    values = {**greedy.as_dict(), "steps": greedy.steps}
    return {name: values[metric].astype(np.float64) for name, metric in columns.items()}


def episode_row(
    metrics: EpisodeMetrics,
    trial_ids: list[int],
    episode: np.ndarray | int,
    random_episode: np.ndarray | bool,
    dropped: tuple[str, ...] = (),
    steps: bool = False,
) -> dict[str, np.ndarray]:
    """Return the columns of one episode of each trial of ``trial_ids``: reward is the
    total, q_change the mean |delta Q| per step, ``steps`` (if asked) the episode's
    length; the metrics in ``dropped`` (the domain's meaningless ones) are left out."""
    columns = {k: v for k, v in metrics.as_dict().items() if k not in dropped}
    n_trials = len(trial_ids)
    length = {"steps": metrics.steps.astype(np.int64)} if steps else {}
    return {
        "trial": np.asarray(trial_ids, dtype=np.int64),
        "episode": np.broadcast_to(np.asarray(episode, dtype=np.int64), (n_trials,)),
        "random": np.broadcast_to(np.asarray(random_episode, dtype=bool), (n_trials,)),
        **length,
        "reward": columns.pop("total_reward"),
        "q_change": columns.pop("q_change") / metrics.steps,
        **columns,
    }


def diverged(
    error: SimulationDiverged,
    seeds: list[np.random.SeedSequence],
    trial_ids: list[int],
    where: str,
) -> SimulationDiverged:
    """Return the engine's error re-addressed to the trial's global id, seed and episode
    (``where``: e.g. "episode 3")."""
    seq = seeds[error.trial]
    # The engine's own detail (the diverged state) follows its "... at control step N".
    detail = str(error).partition(f"at control step {error.step}")[2].strip()
    return SimulationDiverged(
        trial_ids[error.trial],
        error.step,
        f"of {where} (seed entropy={seq.entropy}, spawn_key={seq.spawn_key}, "
        f"chunk position {error.trial}) {detail}",
    )


class TrajectoryRecorder:
    """Keeps the step-by-step trajectory of a few (trial, episode) pairs; cheap when idle."""

    def __init__(
        self, local_trials: list[int], trial_ids: list[int], episodes: set[int], *,
        with_row: bool = False,
    ):  # fmt: skip
        self.local_trials = np.asarray(local_trials, dtype=np.int64)
        self.trial_ids = np.asarray(trial_ids, dtype=np.int64)
        self.episodes = episodes
        self.with_row = with_row  # add each row's position in the chunk (``row``)
        self.recording: dict[int, tuple[int, list[dict]]] = {}  # trial -> (episode, rows)
        self.frames: list[pd.DataFrame] = []

    def start(self, engine: LockstepEngine, rows, episodes, states: np.ndarray) -> None:
        """Begin the episodes ``episodes[i]`` of the trials ``rows``; record the initial
        state (step 0, action -1) of those chosen."""
        chosen = [
            int(i) for i in np.intersect1d(self.local_trials, rows) if episodes[i] in self.episodes
        ]
        if not chosen:
            return
        offsets = state_offsets(engine.model)
        model, joints = engine.model, engine.domain.joints
        self.columns = {
            **{f"qpos_{j}": offsets["qpos"] + int(model.joint(j).qposadr[0]) for j in joints},
            **{f"qvel_{j}": offsets["qvel"] + int(model.joint(j).dofadr[0]) for j in joints},
        }
        zeros = np.zeros(engine.n_trials)
        steps, actions = np.zeros(engine.n_trials, dtype=np.int64), np.full(engine.n_trials, -1)
        for i in chosen:
            self.recording[i] = (int(episodes[i]), [])
        self._append(engine, chosen, steps, states, actions, zeros, zeros, zeros)

    def observe(self, engine, steps: np.ndarray, states, actions, outcome) -> None:
        """Record the state each recorded trial reached at its step ``steps[i]``."""
        if self.recording:
            self._append(
                engine, list(self.recording), steps, states, actions, outcome.rewards,
                outcome.bar_angle, outcome.bar_velocity,
            )  # fmt: skip

    def end(self, rows) -> None:
        """Close the recorded episodes of the trials ``rows`` (their episodes ended)."""
        for i in rows:
            if int(i) in self.recording:
                self.frames.append(pd.DataFrame(self.recording.pop(int(i))[1]))

    def _append(self, engine, trials, steps, states, actions, rewards, bar_angle, bar_velocity):
        physics = engine.state
        for i in trials:
            episode, buffer = self.recording[i]
            buffer.append(
                {
                    **({"row": i} if self.with_row else {}),
                    "trial": int(self.trial_ids[i]),
                    "episode": episode,
                    "step": int(steps[i]),
                    "time": int(steps[i]) * engine.cfg.control_period,
                    "state": int(states[i]),
                    "action": int(actions[i]),
                    "reward": float(rewards[i]),
                    "bar_angle": float(bar_angle[i]),
                    "bar_velocity": float(bar_velocity[i]),
                    **{name: float(physics[i, col]) for name, col in self.columns.items()},
                }
            )

    def table(self) -> pd.DataFrame | None:
        """Return the recorded rows sorted by trial, episode, step (None if nothing chosen)."""
        if not self.frames:
            return None
        table = pd.concat(self.frames, ignore_index=True)
        order = ["row"] if self.with_row else ["trial"]
        return table.sort_values([*order, "episode", "step"], kind="stable", ignore_index=True)
