"""lsq.run.trajectories: a re-simulated trial must reproduce its table."""

import pytest

from lsq import seeding
from lsq.run import trajectories
from lsq.run.config import compose, to_trial
from lsq.td import learn

CONFIG = {"task": {"name": "giant_swing", "episodes": 2, "episode_steps": 40},
          "agent": {"name": "ls_q"}, "seed": 11}  # fmt: skip


def table_of(trials: list[int]):
    """Return the episode table of ``trials`` of CONFIG in their own chunk."""
    trial = to_trial(compose(["task=giant_swing", "agent=ls_q", "task.episodes=2",
                              "task.episode_steps=40", "seed=11"]))  # fmt: skip
    seeds = [seeding.trial_seed(CONFIG["seed"], t) for t in trials]
    return learn.run_chunk(trial.task, trial.agent, seeds, trials)


def test_a_re_simulated_trial_records_its_last_episode():
    recorded = trajectories.resimulate(CONFIG, [1, 3], table_of([1, 3]))
    assert sorted(recorded.trial.unique()) == [1, 3]
    assert set(recorded.episode) == {1}
    assert (recorded.groupby("trial").step.agg(["min", "max"]).to_numpy() == [0, 40]).all()


def test_a_trial_that_does_not_reproduce_its_table_is_an_error():
    expected = table_of([0]).copy()
    expected.loc[expected.index[-1], "reward"] += 1e-9
    with pytest.raises(trajectories.ReproductionError, match=r"trials \[0\] did not reproduce"):
        trajectories.resimulate(CONFIG, [0], expected)
