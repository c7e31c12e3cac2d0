"""Batch jobs: several problems of one condition in one job, with the same results."""

from __future__ import annotations

import copy
import json
import subprocess
import sys

import jsonschema
import pandas as pd
import pytest
import yaml

from lsq.bandits.config import BanditTaskConfig, EpsilonGreedyConfig, LSConfig, ThompsonConfig
from lsq.bandits.simulate import run_chunk, run_chunks
from lsq.run import batch as batch_app
from lsq.run.plan import Plan
from lsq.seeding import trial_seeds
from lsq.td import learn
from lsq.validation import ConfigError
from tests.conftest import trim_claims


def grid(config: dict, batch) -> dict:
    """Return a config of only the bandit grid experiment (45 problems), with ``batch``."""
    config = copy.deepcopy(config)
    experiment = config["experiments"]["bandit_grid"]
    experiment["batch"] = batch
    config["experiments"] = {"bandit_grid": experiment}
    return trim_claims(config)


@pytest.mark.parametrize(
    ("batch", "groups", "last"), [(1, 45, 1), (10, 5, 5), (45, 1, 45), ("all", 1, 45)]
)
def test_batch_groups_the_problems_of_each_condition(config, batch, groups, last):
    experiment = Plan(grid(config, batch), "paper", validate=False).experiments["bandit_grid"]
    chunks = experiment.chunks()
    assert len(chunks) == groups * len(experiment.conditions)
    covered = [p for c in chunks if c.condition == "ls" for p in c.problems]
    assert covered == list(experiment.problems)  # every problem once, in order
    assert len(chunks[-1].problems) == last
    if batch == 1:
        assert [c.group for c in chunks[:2]] == [chunks[0].problems[0]] * 2  # ls, ucb1_tuned
        assert not chunks[0].batched
    else:
        assert chunks[0].group == "batch-000" and chunks[0].batched


def test_a_batch_job_has_each_problems_overrides(config):
    plan = Plan(grid(config, "all"), "paper", validate=False)
    chunk = plan.chunk("bandit_grid", "batch-000", "ucb1_tuned", "chunk-000")
    overrides = plan.problem_overrides(chunk)
    assert len(overrides) == 45
    assert "task.probs=[0.15,0.05]" in overrides[0] and "agent=ucb1_tuned" in overrides[0]
    assert "problem=probs0.95-0.85" in overrides[-1]
    with pytest.raises(ValueError, match="several problems"):
        plan.trial_overrides(chunk)


@pytest.mark.parametrize("batch", [0, -2, 1.5, "some", True])
def test_bad_batch_is_refused_naming_it(config, schema, batch):
    bad = grid(config, batch)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)
    with pytest.raises(ConfigError, match=f"batch={batch!r}"):
        Plan(bad, "smoke", validate=False)


def test_a_problem_may_not_take_a_batch_directory_name(config):
    bad = copy.deepcopy(config)
    bad["experiments"]["bandit"]["problems"]["batch-001"] = ["task.probs=[0.6,0.4]"]
    with pytest.raises(ConfigError, match="'batch-001' is not allowed"):
        Plan(bad, "smoke", validate=False)


TASKS = [
    BanditTaskConfig(probs=[0.6, 0.4], horizon=300, checkpoints=30),
    BanditTaskConfig(probs=[0.9, 0.8, 0.8], horizon=300, checkpoints=30),
    BanditTaskConfig(probs=[0.2, 0.1], horizon=300, checkpoints=30),
    BanditTaskConfig(prior="uniform", arms=2, horizon=300, checkpoints=30),
    BanditTaskConfig(probs=[0.55, 0.45], horizon=200, checkpoints=30),
]


@pytest.mark.parametrize(
    "agent", [LSConfig(), ThompsonConfig(), EpsilonGreedyConfig(schedule="decaying")], ids=str
)
def test_stacked_chunks_equal_each_chunk_alone(agent):
    # Tasks 0, 2 and 3 stack (2 arms, same horizon); 1 (3 arms) and 4 (horizon) do not.
    items = [
        (task, agent, trial_seeds(5, 7 * i, 6), list(range(7 * i, 7 * i + 6)))
        for i, task in enumerate(TASKS)
    ]
    stacked = run_chunks(items)
    for item, table in zip(items, stacked, strict=True):
        pd.testing.assert_frame_equal(table, run_chunk(*item), check_exact=True)


def trial_command(module: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", module, *args], capture_output=True, text=True, check=False
    )


PROBLEMS = {"pa": ["task.probs=[0.6,0.4]"], "pb": ["task.probs=[0.9,0.8]"]}
COMMON = ["task=bandit", "task.horizon=200", "task.checkpoints=10", "agent=thompson",
          "experiment=demo", "condition=thompson", "seed=3", "trials.count=5"]  # fmt: skip


def assert_batch_equals_each_alone(tmp_path, common: list[str], key: str, items: dict) -> None:
    """Run ``items`` ({name: overrides}, each with ``key=name``) in one lsq.run.batch and each
    alone in lsq.run.trial: the batch's rows and config of each equal its lone run's."""
    batch = tmp_path / "batch.parquet"
    args = [f"--problem={json.dumps([*common, *o, f'{key}={n}'])}" for n, o in items.items()]
    result = trial_command("lsq.run.batch", *args, "--output", str(batch))
    assert result.returncode == 0, result.stderr
    table = pd.read_parquet(batch)
    configs = list(yaml.safe_load_all(batch.with_suffix(".yaml").read_text()))
    assert [c[key] for c in configs] == list(items)
    for name, overrides in items.items():
        alone = tmp_path / f"{name}.parquet"
        result = trial_command(
            "lsq.run.trial", *common, *overrides, f"{key}={name}", f"output={alone}"
        )
        assert result.returncode == 0, result.stderr
        mine = table[table[key] == name].reset_index(drop=True)
        assert len(mine) > 0
        pd.testing.assert_frame_equal(mine, pd.read_parquet(alone), check_exact=True)
        single = yaml.safe_load(alone.with_suffix(".yaml").read_text())
        documented = next(c for c in configs if c[key] == name)
        assert {**documented, "output": None} == {**single, "output": None}


def test_batch_app_writes_what_the_trial_app_writes_for_each_problem(tmp_path):
    assert_batch_equals_each_alone(tmp_path, COMMON, "problem", PROBLEMS)


@pytest.mark.parametrize(
    ("bad", "message"),
    [(["agent.epsilon=3"], "epsilon"), (["task.probs=[0.6,1.5]"], "task.probs[1]=1.5")],
)
def test_batch_app_refuses_a_bad_problem_and_writes_nothing(tmp_path, bad, message):
    out = tmp_path / "batch.parquet"
    good = json.dumps([*COMMON, *PROBLEMS["pa"], "problem=pa"])
    agent = ["agent=epsilon_greedy"] if "epsilon" in message else []
    wrong = json.dumps([*COMMON, *agent, *bad, "problem=pb"])
    result = trial_command(
        "lsq.run.batch", f"--problem={good}", f"--problem={wrong}", "--output", str(out)
    )
    assert result.returncode == 2
    assert message in result.stdout + result.stderr
    assert list(tmp_path.iterdir()) == []


SWING = ["task=giant_swing", "task.episodes=2", "task.episode_steps=60", "experiment=demo",
         "problem=default", "seed=3", "trials.count=3"]  # fmt: skip
CANDIDATES = {  # two that differ in numbers, one in its agent: all in one engine
    "q.eps0.05": ["agent=q_egreedy", "agent.epsilon=0.05", "agent.alpha=0.3"],
    "q.eps0.2": ["agent=q_egreedy", "agent.epsilon=0.2"],
    "soft.tau0.1": ["agent=q_softmax", "agent.tau=0.1"],
}


def test_a_stack_of_candidates_writes_what_each_writes_alone(tmp_path):
    """tuning.stack's jobs: a tuning group's candidates in one lsq.run.batch, stacked in one
    giant-swing engine, each equal cell by cell to its lsq.run.trial run."""
    assert_batch_equals_each_alone(tmp_path, SWING, "condition", CANDIDATES)


READINGS = {  # a scale's stack of conditions whose agents differ in options and class
    "ls_q": ["agent=ls_q"],
    "ls_q_per_state": ["agent=ls_q", "agent.normalize=per_state"],
    "ls_q_td_sign": ["agent=ls_q", "agent.table=td_sign"],
    "ucb_q": ["agent=ucb_q"],
}


def test_a_stack_of_readings_runs_in_one_engine(tmp_path, monkeypatch):
    engines = []
    simulate = learn.simulate
    monkeypatch.setattr(
        learn, "simulate", lambda *a, **k: engines.append(len(a[2])) or simulate(*a, **k)
    )
    out = tmp_path / "stack.parquet"
    problems = [json.dumps([*SWING, *o, f"condition={n}"]) for n, o in READINGS.items()]
    batch_app.main([*(f"--problem={p}" for p in problems), "--output", str(out)])
    assert engines == [3 * len(READINGS)]
    assert pd.read_parquet(out).groupby("condition").size().to_dict() == dict.fromkeys(
        READINGS, 3 * 2
    )


def test_batch_app_refuses_a_pair_given_twice(tmp_path):
    out = tmp_path / "stack.parquet"
    twice = json.dumps([*SWING, *CANDIDATES["q.eps0.2"], "condition=q.eps0.2"])
    result = trial_command("lsq.run.batch", f"--problem={twice}", f"--problem={twice}",
                           "--output", str(out))  # fmt: skip
    assert result.returncode == 2
    assert "default/q.eps0.2" in result.stdout + result.stderr
    assert list(tmp_path.iterdir()) == []
