"""Episodes that end: terminal states, per-trial resets and masking in the lockstep loop.

A tiny numpy domain implements the engine contract: a chain of states 0 .. n, action 1
steps right and action 0 left (not below 0), reward -1 per step, and reaching n is
terminal.  Its episodes end at different steps in different trials.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
import pytest

from lsq.acrobot.config import AcrobotTaskConfig
from lsq.acrobot.engine import LockstepEngine as AcrobotEngine
from lsq.engine import StepOutcome
from lsq.metrics import EpisodeAccumulator
from lsq.protocol import evaluated_after
from lsq.seeding import trial_seeds
from lsq.td import learn
from lsq.td.agents import QEpsilonGreedy, UniformBlocks, make_agent
from lsq.td.config import LSQConfig, QEpsilonGreedyConfig, UCBQConfig
from lsq.td.learn import simulate


@dataclass(frozen=True)
class ChainTask:
    """The chain walk's task config (the protocol fields of every lockstep task)."""

    name: str = "chain"
    length: int = 4  # the goal state
    episode_steps: int = 30
    episodes: int = 5
    random_episodes: int = 1
    greedy_evaluations: int = 2
    random_start: bool = True  # start in 0 .. length - 1, from the INITIAL stream
    control_period: float = 1.0

    def evaluated_after(self, episode: int) -> bool:
        return evaluated_after(self, episode)


class ChainDomain:
    """The chain walk (module docstring); at_target is the goal, success one step there."""

    has_target = True
    terminates = True
    reward_bounds = (-1.0, 0.0)
    dropped_columns = ("forward_rotations", "backward_rotations", "rotations",
                       "first_swing_step", "giant_swing")  # fmt: skip
    greedy_columns = {"greedy_reward": "total_reward", "greedy_steps": "steps",
                      "greedy_success": "success"}  # fmt: skip

    def __init__(self, cfg: ChainTask):
        self.cfg = cfg

    def metric_options(self) -> dict:
        return {"window": 4, "max_period": 2, "success_steps": 1}

    def draw_initial(self, rngs):
        if not self.cfg.random_start:
            return None
        return np.array([rng.integers(self.cfg.length) for rng in rngs], dtype=np.int64)

    def reset(self, position: np.ndarray, out: StepOutcome, initial=None) -> None:
        position[...] = 0 if initial is None else initial
        self.observe(position, out)
        out.rewards[...] = 0.0

    def observe(self, position: np.ndarray, out: StepOutcome) -> None:
        out.states[...] = position
        out.rewards[...] = -1.0
        out.angle[...] = 0.0
        out.velocity[...] = 0.0
        np.equal(position, self.cfg.length, out=out.at_target)
        np.copyto(out.terminal, out.at_target)


class ChainEngine:
    """The lockstep engine of the chain (the contract of lsq.engine), counting its steps."""

    def __init__(self, cfg: ChainTask, n_trials: int, *, threads: int = 1):
        self.cfg, self.domain, self.n_trials = cfg, ChainDomain(cfg), n_trials
        self.n_states, self.n_actions = cfg.length + 1, 2
        self.position = np.zeros(n_trials, dtype=np.int64)
        self.outcome = self._outcome(n_trials)
        self.actions: list[np.ndarray] = []

    @staticmethod
    def _outcome(n: int) -> StepOutcome:
        return StepOutcome(
            states=np.zeros(n, dtype=np.int64), rewards=np.zeros(n), angle=np.zeros(n),
            velocity=np.zeros(n), at_target=np.zeros(n, bool), terminal=np.zeros(n, bool),
        )  # fmt: skip

    def reset(self, initial=None) -> np.ndarray:
        self.domain.reset(self.position, self.outcome, initial)
        return self.outcome.states.copy()

    def reset_trials(self, mask, initial=None) -> None:
        position, out = np.zeros(int(mask.sum()), dtype=np.int64), self._outcome(int(mask.sum()))
        self.domain.reset(position, out, initial)
        self.position[mask] = position
        for name in ("states", "rewards", "angle", "velocity", "at_target", "terminal"):
            getattr(self.outcome, name)[mask] = getattr(out, name)

    def step(self, actions: np.ndarray) -> StepOutcome:
        self.actions.append(actions.copy())
        self.position += np.where(actions == 1, 1, -1)
        np.clip(self.position, 0, self.cfg.length, out=self.position)
        self.domain.observe(self.position, self.outcome)
        return self.outcome

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        pass


TASK = ChainTask()
AGENTS = [QEpsilonGreedyConfig(epsilon=0.3, gamma=0.9), LSQConfig(gamma=0.9), UCBQConfig()]


def run(task, agent, seeds, ids, **kwargs):
    return simulate(task, agent, seeds, ids, engine=ChainEngine(task, len(seeds)), **kwargs)


def test_a_terminal_target_does_not_bootstrap_and_a_time_out_does():
    # Two states; Q[1] = [5, 3]: from state 0 with r = 1, alpha 0.1, gamma 0.9, the
    # terminal target is 1 (dQ = 0.1) and the time-out's 1 + 0.9 x 5 = 5.5 (dQ = 0.55).
    rngs = [np.random.default_rng(i) for i in range(2)]
    agent = make_agent(QEpsilonGreedyConfig(alpha=0.1, gamma=0.9), 2, 2, 2, (0.0, 1.0), rngs)
    agent.Q[:, 1] = [5.0, 3.0]
    zeros, ones = np.zeros(2, dtype=np.int64), np.ones(2, dtype=np.int64)
    change = agent.update(zeros, zeros, np.ones(2), ones, terminal=np.array([True, False]))
    np.testing.assert_allclose(change, [0.1, 0.55], rtol=1e-15)
    np.testing.assert_allclose(agent.Q[:, 0, 0], [0.1, 0.55], rtol=1e-15)
    # On a subset of rows: trial 1 only, a terminal now: 0.55 + 0.1 (1 - 0.55).
    agent.update(zeros[:1], zeros[:1], np.ones(1), ones[:1], rows=np.array([1]),
                 terminal=np.array([True]))  # fmt: skip
    np.testing.assert_allclose(agent.Q[:, 0, 0], [0.1, 0.595], rtol=1e-15)


def test_q_bounds_cover_returns_of_any_length():
    rngs = [np.random.default_rng(0)]
    agent = make_agent(QEpsilonGreedyConfig(gamma=0.5), 1, 1, 2, (-1.0, 0.0), rngs)
    assert (agent.Q_lo.tolist(), agent.Q_hi.tolist()) == ([-2.0], [0.0])
    agent = make_agent(QEpsilonGreedyConfig(gamma=0.5), 1, 1, 2, (-1.0, 3.0), rngs)
    assert (agent.Q_lo.tolist(), agent.Q_hi.tolist()) == ([-2.0], [6.0])
    agent = make_agent(QEpsilonGreedyConfig(gamma=0.5), 1, 1, 2, (0.5, 1.0), rngs)
    assert (agent.Q_lo.tolist(), agent.Q_hi.tolist()) == ([0.5], [2.0])  # one step: 0.5
    for gamma in (0.0, 0.5, 0.9, 0.95, 0.99):  # (0, 1): the floats of r / (1 - gamma)
        agent = make_agent(QEpsilonGreedyConfig(gamma=gamma), 1, 1, 2, (0.0, 1.0), rngs)
        assert agent.Q_lo[0] == 0.0 and agent.Q_hi[0] == 1.0 / (1 - gamma)


def test_the_loop_passes_terminal_at_the_goal_and_not_at_a_time_out(monkeypatch):
    seen = []
    real = QEpsilonGreedy.update

    def update(self, s, a, r, s_next, rows=None, terminal=None):
        seen.append((np.asarray(s_next).copy(), np.asarray(terminal).copy()))
        return real(self, s, a, r, s_next, rows, terminal)

    monkeypatch.setattr(QEpsilonGreedy, "update", update)
    run(TASK, AGENTS[0], trial_seeds(1, 0, 3), [0, 1, 2])
    s_next = np.concatenate([s for s, _ in seen])
    terminal = np.concatenate([t for _, t in seen])
    np.testing.assert_array_equal(terminal, s_next == TASK.length)
    assert terminal.any() and not terminal.all()


@pytest.mark.parametrize("agent", AGENTS, ids=lambda cfg: cfg.name)
def test_a_trial_gives_the_same_rows_alone_or_in_a_chunk(agent, monkeypatch):
    seeds = trial_seeds(7, 0, 4)
    chunk = run(TASK, agent, seeds, [0, 1, 2, 3]).episodes
    # The trials' episodes end at different steps (the point of this test).
    assert chunk.groupby("episode").steps.nunique().max() > 1
    for trial in range(4):
        alone = run(TASK, agent, seeds[trial : trial + 1], [trial]).episodes
        pd.testing.assert_frame_equal(
            chunk[chunk.trial == trial].reset_index(drop=True), alone, check_exact=True
        )
    # ... stacked with another alpha too: each part is its chunk alone.
    other = replace(agent, alpha=0.3)
    items = [(TASK, agent, seeds[:2], [0, 1]), (TASK, other, seeds[:3], [0, 1, 2])]
    monkeypatch.setattr(learn, "open_engine", lambda task, n, threads=1: ChainEngine(task, n))
    stacked = learn.run_chunks(items)
    for item, table in zip(items, stacked, strict=True):
        pd.testing.assert_frame_equal(table, run(*item).episodes, check_exact=True)


def test_agents_of_other_classes_stack_while_their_episodes_end_apart(monkeypatch):
    # Three agent classes and two LS-Q readings in one engine, their episodes (greedy ones
    # included) ending at different steps: each call's rows are split among the agents,
    # and every condition's table is the one it gets alone.
    agents = [*AGENTS, LSQConfig(gamma=0.9, normalize="per_state", selection="softmax")]
    items = [(TASK, agent, trial_seeds(11, 0, 3), [0, 1, 2]) for agent in agents]
    monkeypatch.setattr(learn, "open_engine", lambda task, n, threads=1: ChainEngine(task, n))
    stacked = learn.run_chunks(items)
    assert pd.concat(stacked).groupby("episode").steps.nunique().max() > 1
    for item, table in zip(items, stacked, strict=True):
        pd.testing.assert_frame_equal(table, run(*item).episodes, check_exact=True)


def test_every_trial_runs_its_episodes_and_steps_add_up(monkeypatch):
    updates = np.zeros(5, dtype=np.int64)
    real = QEpsilonGreedy.update

    def update(self, s, a, r, s_next, rows=None, terminal=None):
        np.add.at(updates, np.arange(5) if rows is None else rows, 1)
        return real(self, s, a, r, s_next, rows, terminal)

    monkeypatch.setattr(QEpsilonGreedy, "update", update)
    task = replace(TASK, episodes=6, greedy_evaluations=0, episode_steps=12)
    engine = ChainEngine(task, 5)
    table = simulate(task, AGENTS[0], trial_seeds(3, 0, 5), [0, 1, 2, 3, 4], engine=engine).episodes
    assert table[["trial", "episode"]].values.tolist() == [
        [t, e] for t in range(5) for e in range(6)
    ]
    assert table.steps.dtype == np.int64 and table.steps.between(1, 12).all()
    # Each trial's updates (its learning steps, no more: finished trials are masked).
    np.testing.assert_array_equal(table.groupby("trial").steps.sum().values, updates)
    assert len(set(updates)) > 1
    # An episode shorter than the limit reached the goal (success, one step there), and
    # its reward is -1 per step.
    short = table.steps < 12
    assert short.any() and table.loc[short, "success"].all()
    full = table[table.steps == 12]  # a time-out, or the goal at the last step
    assert (full.success == (full.first_target_step == 11)).all()
    np.testing.assert_array_equal(table.reward, -table.steps.astype(float))
    # The engine kept stepping until the slowest trial was done, finished ones with action 0.
    assert len(engine.actions) == updates.max()
    finished = np.array([np.arange(len(engine.actions)) >= updates[i] for i in range(5)]).T
    assert (np.array(engine.actions)[finished] == 0).all()


def test_greedy_evaluations_per_trial(monkeypatch):
    task = replace(TASK, episodes=4, greedy_evaluations=2, episode_steps=15)
    greedy_calls = []
    real = QEpsilonGreedy.greedy

    def greedy(self, s, u, rows=None):
        greedy_calls.append(None if rows is None else rows.copy())
        return real(self, s, u, rows)

    monkeypatch.setattr(QEpsilonGreedy, "greedy", greedy)
    table = run(task, AGENTS[0], trial_seeds(5, 0, 3), [0, 1, 2]).episodes
    evaluated = table.greedy_reward.notna()
    assert table.loc[evaluated, "episode"].tolist() == [1, 3] * 3
    assert table.loc[evaluated, "greedy_steps"].between(1, 15).all()
    np.testing.assert_array_equal(
        table.loc[evaluated, "greedy_reward"], -table.loc[evaluated, "greedy_steps"]
    )
    assert table.loc[~evaluated, ["greedy_steps", "greedy_success"]].isna().all().all()
    # Some evaluations ran while other trials were learning (a subset of rows).
    assert any(rows is not None for rows in greedy_calls)


def test_greedy_evaluation_leaves_the_learning_episodes_unchanged():
    seeds = trial_seeds(9, 0, 3)
    plain = run(replace(TASK, greedy_evaluations=0), AGENTS[1], seeds, [0, 1, 2]).episodes
    evaluated = run(replace(TASK, greedy_evaluations=5), AGENTS[1], seeds, [0, 1, 2]).episodes
    learning = [c for c in plain.columns if not c.startswith("greedy_")]
    pd.testing.assert_frame_equal(evaluated[learning], plain[learning], check_exact=True)
    assert evaluated.greedy_reward.notna().all() and plain.greedy_reward.isna().all()


def test_uniform_blocks_advance_per_trial():
    def blocks():
        return UniformBlocks([np.random.default_rng(i) for i in range(3)], 2, 5)

    together, apart = blocks(), blocks()
    whole = np.stack([together.next() for _ in range(12)])  # [steps, trials, 2]
    mine = {i: [] for i in range(3)}
    order = np.random.default_rng(0)
    while min(len(v) for v in mine.values()) < 12:
        rows = np.flatnonzero(order.random(3) < 0.5)
        rows = np.array([r for r in rows if len(mine[r]) < 12], dtype=np.int64)
        if len(rows) == 0:
            continue
        for r, u in zip(rows, apart.next(rows), strict=True):
            mine[r].append(u)
    for i in range(3):
        np.testing.assert_array_equal(np.array(mine[i]), whole[:, i])


def test_episode_metrics_reset_and_read_per_trial():
    rng = np.random.default_rng(0)
    steps = [9, 5, 13]  # each trial's episode length
    angles = rng.normal(0, 3, size=(13, 3)).cumsum(axis=0)
    states = rng.integers(4, size=(13, 3))
    at_target = rng.random((13, 3)) < 0.3
    options = {"window": 4, "max_period": 2, "success_steps": 2}
    acc = EpisodeAccumulator(3, 2, **options)
    acc.reset(np.zeros(3))
    # A first episode of trial 1 (3 steps), then trial 1 restarts at its own angle.
    acc.update(states[0], states[0] % 2, np.ones(3), angles[0], at_target=at_target[0])
    acc.reset(np.array([1.0]), rows=np.array([1]))
    t = np.array([1, 0, 1])
    while (t < steps).any():
        rows = np.flatnonzero(t < steps)
        k = t[rows]
        s, angle, hit = states[k, rows], angles[k, rows] + (rows == 1), at_target[k, rows]
        acc.update(s, s % 2, np.ones(len(rows)), angle, at_target=hit, rows=rows)
        t[rows] += 1
    got = acc.result()
    for i in range(3):
        alone = EpisodeAccumulator(1, 2, **options)
        alone.reset(np.array([1.0 if i == 1 else 0.0]))
        one = slice(i, i + 1)
        for k in range(steps[i]):
            s, angle, hit = states[k, one], angles[k, one] + (i == 1), at_target[k, one]
            alone.update(s, s % 2, np.ones(1), angle, at_target=hit)
        for name, value in alone.result().__dict__.items():
            np.testing.assert_array_equal(getattr(got, name)[i : i + 1], value, err_msg=name)
    assert got.steps.tolist() == steps
    np.testing.assert_array_equal(acc.result(np.array([2, 0])).steps, [13, 9])


def test_engine_resets_some_trials_as_a_full_reset_would():
    cfg = AcrobotTaskConfig()
    initial = np.array([[0.3, -0.2], [2.0, 1.0]])
    with AcrobotEngine(cfg, 3) as engine, AcrobotEngine(cfg, 2) as fresh:
        actions = np.random.default_rng(0).integers(engine.n_actions, size=(40, 3))
        engine.reset()
        for a in actions[:20]:
            engine.step(a)
        before = engine.physics_state()[1]
        engine.reset_trials(np.array([True, False, True]), initial)
        np.testing.assert_array_equal(engine.physics_state()[1], before)  # untouched
        fresh.reset(initial)
        np.testing.assert_array_equal(engine.outcome.states[[0, 2]], fresh.outcome.states)
        for a in actions[20:]:
            out = engine.step(a)
            ref = fresh.step(a[[0, 2]])
            # bitwise, the time included: each trial's clock runs from its own reset
            np.testing.assert_array_equal(engine.physics_state()[[0, 2]], fresh.physics_state())
            np.testing.assert_array_equal(out.rewards[[0, 2]], ref.rewards)
        assert engine.steps.tolist() == [20, 40, 20]
