"""The learning protocol, every trial of a chunk in lockstep (METHODS.md section 3).

One loop for every lockstep domain (``lsq.engine.DOMAINS``: the giant swing, dm_control's
acrobot): the engine comes from the task's name, and the domain says which metrics it
has (``dropped_columns``, ``greedy_columns``, ``metric_options``).

Each trial runs ``task.episodes`` episodes of ``task.episode_steps`` control steps, each
from the domain's start, hanging still (``engine.reset()``; the acrobot's
``initial_state=random``: the suite's uniform angles, drawn from the trial's INITIAL
stream).  In the first ``task.random_episodes`` episodes
the robot acts uniformly at random and the agent learns from it; afterwards the agent
chooses.  The agent learns from every transition, the last of an episode included
(bootstrapping from the state it reached: the episode ends by the clock, not by a goal).

Stacking: ``run_chunks`` runs the chunks of one task config whose agents differ at most
in numeric parameters (alpha, gamma, ...: ``lsq.td.agents.PER_TRIAL``) in one engine,
each trial with its own parameters, so a sensitivity grid's problems share one
simulation (fewer, larger MuJoCo rollouts and NumPy calls per step); each chunk's table
equals the one it gets alone.

Greedy evaluation (``task.greedy_evaluations`` = n > 0): after n evenly spaced episodes,
the last of them the last episode (``task.evaluated_after``), one more episode from
hanging still with the agent's policy without exploration (``agent.greedy``) and no
learning; its metrics fill that episode's ``greedy_*`` columns (NaN on the others).  It
tells what the agent has learned apart from how it explores: the stagnant-loop detector
sees an epsilon-greedy agent's random actions as breaks in its loop, a greedy episode
shows whether the loop is there.  Its tie-breaking uniforms come from the trial's
EVALUATION stream, so the learning episodes are the same with or without evaluation.

Random numbers, per trial (``lsq.seeding``): the random episodes' actions come from the
trial's TASK stream (the engine itself draws nothing: every episode starts hanging
still), so every agent sees the same random episodes on the same trial; the agent's own
choices come from its AGENT stream.  Neither depends on the chunk the trial runs in.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from tqdm import tqdm

from lsq.engine import LockstepEngine, SimulationDiverged, open_engine, state_offsets
from lsq.seeding import AGENT, EVALUATION, INITIAL, TASK, stream
from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.engine import GiantSwingDomain
from lsq.swing.metrics import EpisodeAccumulator, EpisodeMetrics
from lsq.td.agents import UNIFORM_BLOCK, QLearningAgent, UniformBlocks, make_agent, shared_options
from lsq.td.config import QLearningConfig

# The engine clips every reward to [0, 1] (GIANT_SWING.md); LS-Q and UCB-Q normalise Q by
# these bounds divided by (1 - gamma).
REWARD_BOUNDS = (0.0, 1.0)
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

    Items with equal task configs and agents that share their options (all but the
    numeric parameters) run stacked in one engine, one agent config per trial.
    """
    groups: dict[str, list[int]] = {}
    for i, (task, agent, seeds, trial_ids) in enumerate(items):
        if len(seeds) != len(trial_ids):
            raise ValueError(f"{len(seeds)} seeds but {len(trial_ids)} trial ids")
        groups.setdefault(repr((task, shared_options(agent))), []).append(i)
    tables: list[pd.DataFrame | None] = [None] * len(items)
    for members in groups.values():
        agents, seeds, trial_ids, sizes = [], [], [], []
        for i in members:
            _, agent, seeds_i, ids = items[i]
            agents += [agent] * len(ids)
            seeds += seeds_i
            trial_ids += list(ids)
            sizes.append(len(ids))
        task = items[members[0]][0]
        table = simulate(task, agents, seeds, trial_ids, threads=threads, progress=progress)
        rows = np.cumsum([0, *sizes]) * task.episodes
        for i, start, stop in zip(members, rows[:-1], rows[1:], strict=True):
            tables[i] = table.episodes.iloc[start:stop].reset_index(drop=True)
    return tables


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
) -> ChunkResult:
    """Return the per-episode table and, for ``record_trials`` (global ids) x
    ``record_episodes`` (0-based), their step-by-step trajectories.

    ``task``: a lockstep domain's task config (``lsq.engine.DOMAINS``).
    ``agent``: one config for every trial, or one per trial (see ``lsq.td.agents``).
    The table holds each trial's episodes in turn, trials in the order of ``trial_ids``
    (which may repeat when chunks are stacked).  Table columns: trial, episode (0-based),
    random (a random-action episode), reward (total in the episode), q_change (mean
    |delta Q[s,a]| per step), and the episode metrics of ``lsq.swing.metrics`` (defined
    there): rotations (= forward_rotations + backward_rotations), max_amplitude (rad, in
    [0, pi]), first_swing_step (-1 if none), stagnant, giant_swing (a sustained one-way giant swing
    over the last quarter of the episode), loop_period, loop_match, less the domain's
    ``dropped_columns`` and plus its target metrics (the acrobot: success,
    longest_at_target, first_target_step); then the domain's ``greedy_columns`` (float,
    NaN where there was none; the giant swing's are ``GREEDY_COLUMNS``).
    Trajectory columns: trial, episode, step (0 is the reset state, action -1), time,
    state, action (the one that led to this row), reward, bar_angle, bar_velocity (the
    domain's metric angle and its rate), qpos_<joint>, qvel_<joint>.
    """
    if len(seeds) != len(trial_ids):
        raise ValueError(f"{len(seeds)} seeds but {len(trial_ids)} trial ids")
    if record_trials and len(set(trial_ids)) < len(trial_ids):
        raise ValueError("record_trials needs distinct trial ids (not stacked chunks)")
    unknown = sorted(set(record_trials) - set(trial_ids))
    if unknown:
        raise ValueError(f"record_trials {unknown} are not in this chunk's trials")
    n_trials, steps = len(seeds), task.episode_steps
    protocol_rngs = [stream(seq, TASK) for seq in seeds]
    agent_rngs = [stream(seq, AGENT) for seq in seeds]
    initial_rngs = [stream(seq, INITIAL) for seq in seeds]
    ties = UniformBlocks([stream(seq, EVALUATION) for seq in seeds], 1, UNIFORM_BLOCK)
    recorder = TrajectoryRecorder(
        [trial_ids.index(t) for t in record_trials], trial_ids, set(record_episodes)
    )
    rows = []
    with open_engine(task, n_trials, threads=threads) as engine:
        domain = engine.domain
        policy = make_agent(
            agent, n_trials, engine.n_states, engine.n_actions, REWARD_BOUNDS, agent_rngs
        )
        metrics = EpisodeAccumulator(n_trials, engine.n_actions, **domain.metric_options())
        bar = tqdm(range(task.episodes), disable=not progress, file=sys.stderr, unit="episode")
        for episode in bar:
            random_episode = episode < task.random_episodes
            if random_episode:
                random_actions = np.stack(
                    [rng.integers(engine.n_actions, size=steps) for rng in protocol_rngs]
                )
            s = engine.reset(domain.draw_initial(initial_rngs))
            metrics.reset(engine.outcome.angle)
            recorder.start(engine, episode, s)
            for step in range(steps):
                a = random_actions[:, step] if random_episode else policy.act(s)
                try:
                    outcome = engine.step(a)
                except SimulationDiverged as error:
                    raise diverged(error, seeds, trial_ids, f"episode {episode}") from error
                s_next = outcome.states.copy()
                q_change = policy.update(s, a, outcome.rewards, s_next)
                metrics.update(s, a, outcome.rewards, outcome.angle, q_change, outcome.at_target)
                recorder.observe(engine, step + 1, s_next, a, outcome)
                s = s_next
            row = episode_row(
                metrics.result(), trial_ids, episode, random_episode, domain.dropped_columns
            )
            greedy = None
            if task.evaluated_after(episode):
                try:
                    greedy = evaluate(engine, policy, metrics, ties)
                except SimulationDiverged as error:
                    where = f"the greedy evaluation after episode {episode}"
                    raise diverged(error, seeds, trial_ids, where) from error
            rows.append({**row, **greedy_columns(greedy, n_trials, domain.greedy_columns)})
        bar.close()
    episodes = pd.concat([pd.DataFrame(r) for r in rows], ignore_index=True)
    # Rows come episode by episode; reorder them trial by trial (by position, not id).
    by_trial = np.arange(len(episodes)).reshape(task.episodes, n_trials).T.ravel()
    episodes = episodes.iloc[by_trial].reset_index(drop=True)
    return ChunkResult(episodes, recorder.table())


def evaluate(
    engine: LockstepEngine,
    policy: QLearningAgent,
    metrics: EpisodeAccumulator,
    ties: UniformBlocks,
) -> EpisodeMetrics:
    """Return the metrics of one greedy episode from the domain's default start (hanging
    still): ``policy.greedy``'s actions (ties broken by ``ties``), nothing learned."""
    s = engine.reset()
    metrics.reset(engine.outcome.angle)
    for _ in range(engine.cfg.episode_steps):
        a = policy.greedy(s, ties.next()[:, 0])
        outcome = engine.step(a)
        metrics.update(s, a, outcome.rewards, outcome.angle, at_target=outcome.at_target)
        s = outcome.states.copy()
    return metrics.result()


def greedy_columns(
    greedy: EpisodeMetrics | None, n_trials: int, columns: dict[str, str] = GREEDY_COLUMNS
) -> dict[str, np.ndarray]:
    """Return the ``greedy_*`` columns (name -> metric) of one episode's rows (NaN if not
    evaluated)."""
    if greedy is None:
        return {name: np.full(n_trials, np.nan) for name in columns}
    values = greedy.as_dict()
    return {name: values[metric].astype(np.float64) for name, metric in columns.items()}


def episode_row(
    metrics: EpisodeMetrics,
    trial_ids: list[int],
    episode: int,
    random_episode: bool,
    dropped: tuple[str, ...] = (),
) -> dict[str, np.ndarray]:
    """Return one episode's columns: reward is the total, q_change the mean |delta Q|;
    the metrics in ``dropped`` (the domain's meaningless ones) are left out."""
    columns = {k: v for k, v in metrics.as_dict().items() if k not in dropped}
    n_trials = len(trial_ids)
    return {
        "trial": np.asarray(trial_ids, dtype=np.int64),
        "episode": np.full(n_trials, episode, dtype=np.int64),
        "random": np.full(n_trials, random_episode),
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

    def __init__(self, local_trials: list[int], trial_ids: list[int], episodes: set[int]):
        self.local_trials = np.asarray(local_trials, dtype=np.int64)
        self.trial_ids = np.asarray(trial_ids, dtype=np.int64)
        self.episodes = episodes
        self.active = False
        self.frames: list[pd.DataFrame] = []

    def start(self, engine: LockstepEngine, episode: int, states: np.ndarray) -> None:
        """Begin an episode; record its initial state (step 0, action -1) if it is chosen."""
        self.active = len(self.local_trials) > 0 and episode in self.episodes
        if not self.active:
            return
        self.episode = episode
        offsets = state_offsets(engine.model)
        model, joints = engine.model, engine.domain.joints
        self.columns = {
            **{f"qpos_{j}": offsets["qpos"] + int(model.joint(j).qposadr[0]) for j in joints},
            **{f"qvel_{j}": offsets["qvel"] + int(model.joint(j).dofadr[0]) for j in joints},
        }
        self.buffer: list[dict] = []
        zeros = np.zeros(engine.n_trials)
        actions = np.full(engine.n_trials, -1)
        self._append(engine, 0, states, actions, zeros, zeros, zeros)

    def observe(self, engine, step: int, states, actions, outcome) -> None:
        """Record the state reached at ``step`` by ``actions`` (if this episode is chosen)."""
        if self.active:
            self._append(
                engine, step, states, actions, outcome.rewards, outcome.bar_angle,
                outcome.bar_velocity,
            )  # fmt: skip
            if step == engine.cfg.episode_steps:
                self.frames.append(pd.DataFrame(self.buffer))
                self.active = False

    def _append(self, engine, step, states, actions, rewards, bar_angle, bar_velocity) -> None:
        physics = engine.state
        for i in self.local_trials:
            self.buffer.append(
                {
                    "trial": int(self.trial_ids[i]),
                    "episode": self.episode,
                    "step": step,
                    "time": step * engine.cfg.control_period,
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
        return table.sort_values(["trial", "episode", "step"], kind="stable", ignore_index=True)
