"""lsq.run.trajectories: the trial jobs' recorded motion is what a trial re-simulated alone
records, and a re-simulation that does not reproduce its table or its motion is an error."""

import numpy as np
import pandas as pd
import pytest

from lsq import seeding
from lsq.run import trajectories
from lsq.run.config import compose, to_trial
from lsq.td import learn

CONFIG = {"task": {"name": "giant_swing", "episodes": 2, "episode_steps": 40},
          "agent": {"name": "ls_q"}, "seed": 11}  # fmt: skip
OVERRIDES = ["task=giant_swing", "task.episodes=2", "task.episode_steps=40", "seed=11"]


def trial_of(agent: str):
    return to_trial(compose([*OVERRIDES, f"agent={agent}"]))


def table_of(trials: list[int]):
    """Return the episode table of ``trials`` of CONFIG in their own chunk."""
    trial = trial_of("ls_q")
    seeds = [seeding.trial_seed(CONFIG["seed"], t) for t in trials]
    return learn.run_chunk(trial.task, trial.agent, seeds, trials)


def recorded(agents=("ls_q", "q_egreedy"), trials=(0, 1, 2)):
    """Return each agent's ChunkResult of ``trials``, all stacked in one engine, recording."""
    seeds = [seeding.trial_seed(CONFIG["seed"], t) for t in trials]
    items = [(t.task, t.agent, seeds, list(trials)) for t in map(trial_of, agents)]
    return learn.run_chunks_recorded(items)


def labelled(motion: pd.DataFrame, condition: str) -> pd.DataFrame:
    return motion.assign(problem="default", condition=condition)


def test_a_re_simulated_trial_records_its_last_episode():
    again = trajectories.resimulate(CONFIG, [1, 3], table_of([1, 3]))
    assert sorted(again.trial.unique()) == [1, 3]
    assert set(again.episode) == {1}
    assert (again.groupby("trial").step.agg(["min", "max"]).to_numpy() == [0, 40]).all()


def test_a_trial_that_does_not_reproduce_its_table_is_an_error():
    expected = table_of([0]).copy()
    expected.loc[expected.index[-1], "reward"] += 1e-9
    with pytest.raises(trajectories.ReproductionError, match=r"trials \[0\] did not reproduce"):
        trajectories.resimulate(CONFIG, [0], expected)


def test_stacked_recording_is_each_trial_re_simulated_alone_bit_for_bit():
    ls_q, q_egreedy = recorded()
    assert ls_q.trajectories is not None and "row" not in ls_q.trajectories
    assert set(ls_q.trajectories.trial) == {0, 1, 2} and set(ls_q.trajectories.episode) == {1}
    for trial in (0, 2):
        again = trajectories.resimulate(CONFIG, [trial], table_of([trial]))
        mine = ls_q.trajectories[ls_q.trajectories.trial == trial].reset_index(drop=True)
        pd.testing.assert_frame_equal(mine, again, check_exact=True)
    # the other agent's rows are its own (the stack is split by condition, not by trial id)
    assert not q_egreedy.trajectories["action"].equals(ls_q.trajectories["action"])
    # recording changes nothing of the episode tables
    seeds = [seeding.trial_seed(CONFIG["seed"], t) for t in (0, 1, 2)]
    plain = learn.run_chunks([(trial_of(a).task, trial_of(a).agent, seeds, [0, 1, 2])
                              for a in ("ls_q", "q_egreedy")])  # fmt: skip
    for mine, theirs in zip((ls_q, q_egreedy), plain, strict=True):
        pd.testing.assert_frame_equal(mine.episodes, theirs, check_exact=True)


def test_the_reproduction_check_catches_a_motion_that_differs_in_one_bit():
    [ls_q] = recorded(agents=("ls_q",), trials=(0,))
    motion = labelled(ls_q.trajectories, "ls_q")
    table = labelled(ls_q.episodes, "ls_q")
    trajectories.check_reproduction(CONFIG, table, motion)  # as recorded: passes
    changed = motion.copy()
    last = changed.index[-1]
    changed.loc[last, "qvel_hip"] = np.nextafter(changed.loc[last, "qvel_hip"], np.inf)
    with pytest.raises(trajectories.ReproductionError, match="recorded motion in 'qvel_hip'"):
        trajectories.check_reproduction(CONFIG, table, changed)


def test_a_chosen_trial_missing_from_the_motion_is_an_error_naming_it():
    [ls_q] = recorded(agents=("ls_q",), trials=(0, 1))
    motion = labelled(ls_q.trajectories, "ls_q")
    chosen = pd.DataFrame([{"condition": "ls_q", "trial": 1, "role": "typical"},
                           {"condition": "ls_q", "trial": 5, "role": "most_stagnant"}])  # fmt: skip
    with pytest.raises(ValueError, match=r"no trial 5 of condition 'ls_q' \(problem 'default'\)"):
        trajectories.chosen_motion(motion, chosen, "default")
    picked = trajectories.chosen_motion(motion, chosen.iloc[:1], "default")
    assert set(picked.trial) == {1} and set(picked.role) == {"typical"}
