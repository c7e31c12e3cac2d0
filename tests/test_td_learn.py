"""The giant-swing learning driver: table shape, chunk independence, protocol, recording."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from lsq.acrobot_v1.config import AcrobotV1TaskConfig
from lsq.cartpole.config import CartpoleTaskConfig
from lsq.gym_task.config import GymTaskConfig
from lsq.seeding import trial_seeds
from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.engine import LockstepEngine, SimulationDiverged
from lsq.td import learn
from lsq.td.agents import LSQ, UCBQ, LSQReadings, StackedAgents, make_agent
from lsq.td.config import LSQConfig, QEpsilonGreedyConfig, QSoftmaxConfig, UCBQConfig
from lsq.td.learn import run_chunk, run_chunks, simulate

TINY = GiantSwingTaskConfig(episode_steps=40, episodes=3, random_episodes=1)
AGENTS = [QEpsilonGreedyConfig(), QSoftmaxConfig(), LSQConfig(), UCBQConfig()]
REQUIRED = [
    "trial", "episode", "random", "reward", "rotations", "max_amplitude",
    "first_swing_step", "stagnant", "q_change",
]  # fmt: skip


@pytest.mark.parametrize("agent", AGENTS, ids=lambda cfg: cfg.name)
def test_one_row_per_trial_and_episode(agent):
    table = run_chunk(TINY, agent, trial_seeds(0, 10, 2), [10, 11])
    assert set(REQUIRED) <= set(table.columns)
    assert len(table) == 2 * TINY.episodes
    assert table[["trial", "episode"]].values.tolist() == [
        [t, e] for t in (10, 11) for e in range(TINY.episodes)
    ]
    assert table["random"].tolist() == [True, False, False] * 2
    assert table["reward"].between(0, TINY.episode_steps).all()
    assert (table["q_change"] > 0).all()
    assert table["stagnant"].dtype == bool
    assert (table["rotations"] >= 0).all() and table["max_amplitude"].between(0, np.pi).all()
    assert table["first_swing_step"].between(-1, TINY.episode_steps - 1).all()


@pytest.mark.parametrize("agent", [QEpsilonGreedyConfig(epsilon=0.3), LSQConfig()], ids=str)
def test_a_trial_gives_the_same_rows_alone_or_in_a_chunk(agent):
    seeds = trial_seeds(7, 0, 3)
    chunk = run_chunk(TINY, agent, seeds, [0, 1, 2])
    alone = run_chunk(TINY, agent, seeds[1:2], [1])
    pd.testing.assert_frame_equal(
        chunk[chunk.trial == 1].reset_index(drop=True), alone.reset_index(drop=True)
    )
    # ... and the trials of a chunk do differ (each has its own streams).
    assert not np.allclose(chunk[chunk.trial == 0].reward, chunk[chunk.trial == 1].reward)


def test_stacked_chunks_give_each_chunk_its_own_table(monkeypatch):
    # Four chunks of a sensitivity grid (same task and agent, other alpha, gamma or
    # epsilon; trial ids repeat across them), one of another agent and one of another
    # task: the first five share one engine, and every table equals its chunk's alone.
    base = QEpsilonGreedyConfig()
    agents = [base, replace(base, alpha=0.3), replace(base, gamma=0.5), replace(base, epsilon=0.4)]
    items = [(TINY, agent, trial_seeds(5, 0, 2), [0, 1]) for agent in agents]
    items.append((TINY, LSQConfig(alpha=0.3), trial_seeds(5, 0, 2), [0, 1]))
    items.append((replace(TINY, bar_angle_bins=6), base, trial_seeds(5, 2, 3), [2, 3, 4]))
    engines = []
    monkeypatch.setattr(
        learn, "simulate", lambda *a, **k: engines.append(len(a[2])) or simulate(*a, **k)
    )
    stacked = run_chunks(items)
    assert engines == [10, 3]  # trials per engine
    for item, table in zip(items, stacked, strict=True):
        pd.testing.assert_frame_equal(table, run_chunk(*item))
    # ... and the parameters do act: each of the grid's tables differs from the base one.
    for table in stacked[1:4]:
        assert not np.allclose(table.q_change, stacked[0].q_change)


# Agents that differ in options and class: LS-Q's readings (every option of docs/ls_q.md
# at least once) beside the three other agents.
READINGS = [
    LSQConfig(),
    LSQConfig(normalize="per_state", count="discounted"),
    LSQConfig(normalize="aspiration", aspiration="running"),
    LSQConfig(table="td_sign", count="discounted"),
    LSQConfig(normalize="aspiration", selection="softmax", alpha=0.3),
    LSQConfig(table="advantage_sign"),
    LSQConfig(selection="softmax", gamma=0.9),
    QEpsilonGreedyConfig(epsilon=0.3),
    QSoftmaxConfig(),
    UCBQConfig(normalize="per_state"),
]
STACKED_TASKS = {
    "giant_swing": replace(TINY, greedy_evaluations=1),
    "cartpole": CartpoleTaskConfig(episode_steps=40, episodes=3, greedy_evaluations=1),
    # Episodes that end at the goal (here greedy ones) while other trials go on.
    "acrobot_v1": AcrobotV1TaskConfig(episodes=1, greedy_evaluations=1),
    # gymnasium's CartPole-v1 through its vector API: episodes that end when the pole falls
    "gymnasium": GymTaskConfig(
        observation={"0": {"bins": 3, "low": -2.4, "high": 2.4}, "2": {"edges": [-0.1, 0, 0.1]}},
        reward_bounds=[0.0, 1.0],
        episodes=2,
        greedy_evaluations=1,
        episode_steps=100,
    ),  # fmt: skip
}


@pytest.mark.parametrize("task", STACKED_TASKS.values(), ids=list(STACKED_TASKS))
def test_agents_of_other_options_and_classes_stack_bit_for_bit(task, monkeypatch):
    # Every reading in one engine; trial ids and seeds repeat across the conditions (as an
    # experiment's conditions share them), and a repeated reading is a condition of its own.
    items = [(task, agent, trial_seeds(3, 0, 2), [0, 1]) for agent in READINGS]
    items.append((task, READINGS[0], trial_seeds(3, 2, 1), [2]))
    engines = []
    monkeypatch.setattr(
        learn, "simulate", lambda *a, **k: engines.append(len(a[2])) or simulate(*a, **k)
    )
    stacked = run_chunks(items)
    assert engines == [2 * len(READINGS) + 1]
    monkeypatch.undo()
    for item, table in zip(items, stacked, strict=True):
        assert table.equals(run_chunk(*item)), item[1]
    if "steps" in stacked[0]:  # some episodes ended early: subsets of rows were routed
        lengths = pd.concat(stacked)[["steps", "greedy_steps"]].to_numpy()
        assert (lengths < task.episode_steps).any()


def test_state_variants_of_one_physics_share_an_engine_bit_for_bit(monkeypatch):
    # Acrobot-v1 on three grids (its state_fields), interleaved with two agents, and one
    # other physics (another step limit): the grids share one engine, each trial on its
    # own grid, and every table equals its chunk's alone; episodes end early, so trials
    # reset in subsets (VariantGrids by rows).
    base = AcrobotV1TaskConfig(episodes=2, greedy_evaluations=1)
    grids = [base, replace(base, theta1_bins=3, dtheta2_bins=9), replace(base, theta2_bins=2)]
    items = [
        (task, agent, trial_seeds(4, 0, 2), [0, 1])
        for agent in (LSQConfig(normalize="aspiration"), QEpsilonGreedyConfig(epsilon=0.3))
        for task in grids
    ]
    items.append((replace(base, episode_steps=300), LSQConfig(), trial_seeds(4, 0, 2), [0, 1]))
    engines = []
    original = learn.open_engine
    monkeypatch.setattr(
        learn,
        "open_engine",
        lambda *a, **k: engines.append((a[1], len(k.get("variants") or [0]))) or original(*a, **k),
    )
    stacked = run_chunks(items)
    assert engines == [(12, 3), (2, 1)]  # (trials, grids) per engine
    monkeypatch.undo()
    for item, table in zip(items, stacked, strict=True):
        assert table.equals(run_chunk(*item)), (item[0], item[1])
    lengths = pd.concat(stacked)[["steps", "greedy_steps"]].to_numpy()
    assert (lengths < base.episode_steps).any()
    # ... and the grids do act: the same seeds and agent give other tables on another grid
    assert not stacked[0].equals(stacked[1]) and not stacked[0].equals(stacked[2])


def test_state_variants_may_differ_in_the_state_fields_only():
    from lsq.acrobot_v1.engine import LockstepEngine as AcrobotV1Engine
    from lsq.engine import open_engine

    base = AcrobotV1TaskConfig()
    with pytest.raises(ValueError, match=r"differ in task.torques"):
        AcrobotV1Engine(base, 2, variants=[(base, 1), (replace(base, torques=[-1.0, 1.0]), 1)])
    with pytest.raises(ValueError, match="state variants of 3 trials for 2"):
        AcrobotV1Engine(base, 2, variants=[(base, 1), (replace(base, theta1_bins=3), 2)])
    with pytest.raises(ValueError, match="declares no state_fields"):
        open_engine(TINY, 2, variants=[(TINY, 2)])
    engine = AcrobotV1Engine(base, 3, variants=[(base, 1), (replace(base, theta1_bins=9), 2)])
    assert engine.n_states == 9 * 6**3  # the largest grid's


def test_one_agent_class_takes_per_trial_parameters_only():
    cfgs = [LSQConfig(), LSQConfig(normalize="per_state")]
    rngs = [np.random.default_rng(i) for i in range(2)]
    with pytest.raises(ValueError, match="may differ only in alpha, gamma, epsilon, tau"):
        LSQ(cfgs, 2, 5, 3, (0.0, 1.0), rngs)
    # make_agent gives the readings one LSQReadings, and other classes agents of their own
    readings = make_agent(cfgs, 2, 5, 3, (0.0, 1.0), rngs)
    assert type(readings) is LSQReadings
    assert readings.per_state.tolist() == [False, True]
    stacked = make_agent([*cfgs, UCBQConfig()], 3, 5, 3, (0.0, 1.0), [*rngs, rngs[0]])
    assert isinstance(stacked, StackedAgents)
    assert [m.tolist() for m in stacked.members] == [[0, 1], [2]]
    assert [type(a) for a in stacked.agents] == [LSQReadings, UCBQ]
    # ... but not those of other classes' options: two UCB-Q normalisations, two agents
    ucb = [UCBQConfig(), UCBQConfig(normalize="per_state")]
    assert [m.tolist() for m in make_agent(ucb, 2, 5, 3, (0.0, 1.0), rngs).members] == [[0], [1]]
    numbers = [cfgs[0], replace(cfgs[0], alpha=0.5)]
    assert type(make_agent(numbers, 2, 5, 3, (0.0, 1.0), rngs)) is LSQ


@pytest.mark.parametrize("agent", [QEpsilonGreedyConfig(), LSQConfig()], ids=lambda c: c.name)
def test_greedy_evaluation_leaves_the_learning_episodes_unchanged(agent):
    seeds = trial_seeds(9, 0, 2)
    plain = run_chunk(TINY, agent, seeds, [0, 1])
    assert plain[list(learn.GREEDY_COLUMNS)].isna().all().all()  # none asked for
    evaluated = run_chunk(replace(TINY, greedy_evaluations=1), agent, seeds, [0, 1])
    learning = [c for c in plain.columns if c not in learn.GREEDY_COLUMNS]
    pd.testing.assert_frame_equal(evaluated[learning], plain[learning])
    # one evaluation: after the last episode (2, of 0, 1, 2)
    done = evaluated["greedy_reward"].notna()
    assert evaluated.loc[done, "episode"].tolist() == [2, 2]
    assert evaluated.loc[done, "greedy_reward"].between(0, TINY.episode_steps).all()
    assert set(evaluated.loc[done, "greedy_stagnant"]) <= {0.0, 1.0}


@pytest.mark.parametrize(
    ("episodes", "evaluations", "after"),
    [(100, 2, [49, 99]), (100, 3, [33, 66, 99]), (4, 2, [1, 3]), (5, 5, [0, 1, 2, 3, 4]),
     (7, 1, [6]), (7, 0, [])],
)  # fmt: skip
def test_greedy_evaluations_are_evenly_spaced_and_end_the_run(episodes, evaluations, after):
    task = GiantSwingTaskConfig(episodes=episodes, greedy_evaluations=evaluations)
    assert [e for e in range(episodes) if task.evaluated_after(e)] == after


def test_greedy_evaluation_runs_the_greedy_policy_without_learning(monkeypatch):
    # A greedy policy that holds posture 0 from hanging still: no rotation, a small
    # periodic swing (a stagnant loop), the same in every trial; and no learning during
    # the evaluation.
    from lsq.td.agents import QEpsilonGreedy

    monkeypatch.setattr(QEpsilonGreedy, "greedy", lambda self, s, u, rows=None: np.zeros_like(s))
    updates = []
    real_update = QEpsilonGreedy.update
    monkeypatch.setattr(
        QEpsilonGreedy, "update", lambda self, *a: updates.append(1) or real_update(self, *a)
    )
    task = GiantSwingTaskConfig(
        episode_steps=400, episodes=1, random_episodes=1, greedy_evaluations=1
    )
    table = run_chunk(task, QEpsilonGreedyConfig(), trial_seeds(2, 0, 3), [0, 1, 2])
    assert len(updates) == task.episode_steps  # the learning episode's steps only
    assert (table["greedy_rotations"] == 0).all()
    assert (table["greedy_stagnant"] == 1.0).all()
    assert table["greedy_loop_period"].between(1, 50).all()
    assert table["greedy_reward"].nunique() == 1 and table["greedy_loop_period"].nunique() == 1


def test_random_episodes_are_uniform_and_shared_by_all_agents():
    task = GiantSwingTaskConfig(episode_steps=900, episodes=1, random_episodes=1)
    seeds = trial_seeds(3, 0, 2)
    runs = [
        simulate(task, agent, seeds, [0, 1], record_trials=[0, 1], record_episodes=[0])
        for agent in (QEpsilonGreedyConfig(), LSQConfig())
    ]
    actions = runs[0].trajectories.query("step > 0").action
    counts = np.bincount(actions, minlength=9)  # 1800 draws, 200 expected per action
    assert stats.chisquare(counts).pvalue > 1e-4
    # Common random numbers: the random episode does not depend on the agent.
    pd.testing.assert_frame_equal(runs[0].trajectories, runs[1].trajectories)
    pd.testing.assert_frame_equal(runs[0].episodes.drop(columns="q_change"),
                                  runs[1].episodes.drop(columns="q_change"))  # fmt: skip


def test_trajectories_of_chosen_trials_and_episodes():
    result = simulate(
        TINY,
        LSQConfig(),
        trial_seeds(0, 0, 3),
        [0, 1, 2],
        record_trials=[2],
        record_episodes=[0, 2],
    )
    traj = result.trajectories
    steps = TINY.episode_steps
    assert len(traj) == 2 * (steps + 1)
    assert set(traj.trial) == {2} and set(traj.episode) == {0, 2}
    assert traj.groupby("episode").step.apply(list).tolist() == [list(range(steps + 1))] * 2
    for column in ["action", "state", "reward", "bar_angle", "bar_velocity", "qpos_hands",
                   "qpos_shoulder", "qpos_hip", "qvel_hands"]:  # fmt: skip
        assert column in traj.columns
    start = traj[traj.step == 0]
    assert (start[["qpos_hands", "qpos_shoulder", "qpos_hip", "bar_velocity"]] == 0).all().all()
    np.testing.assert_array_equal(traj.bar_angle, traj.qpos_hands)
    # The recorded rewards add up to the episode's total in the table.
    totals = traj.groupby("episode").reward.sum()
    table = result.episodes.set_index(["trial", "episode"]).reward
    np.testing.assert_allclose(totals.values, table.loc[2].loc[[0, 2]].values, rtol=1e-12)
    assert simulate(TINY, LSQConfig(), trial_seeds(0, 0, 1), [0]).trajectories is None


def test_divergence_names_the_trial_seed_and_step(monkeypatch):
    real_step = LockstepEngine.step

    def step(self, actions):
        if self.step_count == 5:
            raise SimulationDiverged(1, 6, "(test)")
        return real_step(self, actions)

    monkeypatch.setattr(LockstepEngine, "step", step)
    with pytest.raises(SimulationDiverged) as error:
        run_chunk(TINY, QEpsilonGreedyConfig(), trial_seeds(42, 20, 2), [20, 21])
    message = str(error.value)
    assert error.value.trial == 21 and error.value.step == 6
    assert "trial 21" in message and "episode 0" in message
    assert "entropy=42" in message and "spawn_key=(21,)" in message
    assert message.endswith("(test)") and message.count("diverged") == 1


def test_q_learning_learns_a_better_posture_than_random():
    # One state (no bins, no velocity, no posture): Q-learning must settle on postures whose
    # toe height beats random ones.  Holding the best posture earns ~21 per 100 steps,
    # random actions ~8; greedy Q-learning from Q = 0 sometimes locks onto a mediocre
    # posture, so the claim is about the mean over trials (measured: 1.8 times random).
    task = GiantSwingTaskConfig(
        episode_steps=100, episodes=4, random_episodes=1,
        bar_angle_bins=1, velocity_sign=False, include_posture=False,
    )  # fmt: skip
    table = run_chunk(task, QEpsilonGreedyConfig(gamma=0.5), trial_seeds(3, 0, 8), list(range(8)))
    reward = table.pivot(index="trial", columns="episode", values="reward")
    assert reward[[2, 3]].values.mean() > 1.3 * reward[0].mean()


def test_progress_bar_goes_to_stderr(capsys):
    run_chunk(TINY, QEpsilonGreedyConfig(), trial_seeds(0, 0, 1), [0], progress=True)
    captured = capsys.readouterr()
    assert "episode" in captured.err and captured.out == ""
