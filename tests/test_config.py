"""Bad input is refused before any job runs, with a message naming the key and value."""

from __future__ import annotations

import copy
import subprocess
import sys

import jsonschema
import pytest

from lsq.run.plan import Plan
from lsq.validation import ConfigError
from tests.conftest import trim_claims


def small(config: dict, condition: list[str], problem: list[str] | None = None) -> dict:
    """Return a one-experiment config whose single condition has ``condition`` overrides.

    The experiment is a copy of ``bandit``, or of ``swing`` when the problem's first
    override names a lockstep task (``task=giant_swing``, ``task=acrobot_v1``, ...: it then
    replaces the experiment's task).
    """
    config = copy.deepcopy(config)
    lockstep = bool(problem) and problem[0].startswith("task=") and problem[0] != "task=bandit"
    name = "swing" if lockstep else "bandit"
    experiment = config["experiments"][name]
    if name == "swing":
        trial = [o for o in experiment["trial"] if not o.startswith("task=")]
        experiment["trial"] = [problem[0], *trial]
        problem = problem[1:]
    experiment["conditions"] = {"probe": condition}
    experiment.pop("calibration_agent", None)  # its condition is gone
    experiment["problems"] = {
        "probe": problem or (["task.probs=[0.6,0.4]"] if name == "bandit" else [])
    }
    experiment["target"] = "probe"
    experiment.pop("sweep", None)
    config["experiments"] = {name: experiment}
    return trim_claims(config)


# (condition overrides, problem overrides, text the error must contain)
BAD_OVERRIDES = [
    (["agent=no_such_agent"], None, "no_such_agent"),
    (["agent=ls", "agent.refrence=pool"], None, "refrence"),
    (["agent=epsilon_greedy", "agent.epsilon=1.5"], None, "agent.epsilon=1.5"),
    (["agent=epsilon_greedy", "agent.epsilon=-0.1"], None, "agent.epsilon=-0.1"),
    (["agent=q_bandit", "agent.alpha=0"], None, "agent.alpha=0"),
    (["agent=q_bandit", "agent.alpha=1.5"], None, "agent.alpha=1.5"),
    (["agent=ls"], ["task.probs=[0.6,1.2]"], "task.probs[1]=1.2"),
    (["agent=ls"], ["task.probs=[0.6]"], "task.probs"),
    (["agent=ls"], ["task.horizon=0"], "task.horizon=0"),
    (["agent=ls"], ["task=no_such_task"], "no_such_task"),
    (["agent=q_egreedy"], None, "cannot run on task"),
    (["agent=ls", "seed=3"], None, "sets 'seed'"),
    (["agent=ls", "trials.count=5"], None, "sets 'trials.count'"),
]


# The same for the giant swing's agents and task (the problem's overrides pick the task).
SWING = ["task=giant_swing"]
BAD_OVERRIDES += [
    (["agent=q_egreedy", "agent.gamma=1.0"], SWING, "agent.gamma=1.0"),
    (["agent=ls_q", "agent.gamma=-0.5"], SWING, "agent.gamma=-0.5"),
    (["agent=ls_q", "agent.alpha=0"], SWING, "agent.alpha=0"),
    (["agent=q_egreedy", "agent.epsilon=1.2"], SWING, "agent.epsilon=1.2"),
    (["agent=q_egreedy"], [*SWING, "task.bar_angle_bins=0"], "task.bar_angle_bins=0"),
    (["agent=q_egreedy"], [*SWING, "task.episodes=0"], "task.episodes=0"),
    (["agent=ls"], SWING, "cannot run on task"),
]
# The standard tasks: bins < 2, an empty or repeated action set, a step limit below 1.
ACROBOT_V1, CARTPOLE = ["task=acrobot_v1"], ["task=cartpole"]
BAD_OVERRIDES += [
    (["agent=q_egreedy"], [*ACROBOT_V1, "task.theta1_bins=1"], "task.theta1_bins=1"),
    (["agent=q_egreedy"], [*ACROBOT_V1, "task.dtheta2_bins=0"], "task.dtheta2_bins=0"),
    (["agent=q_egreedy"], [*ACROBOT_V1, "task.torques=[]"], "task.torques"),
    (["agent=q_egreedy"], [*ACROBOT_V1, "task.torques=[1.0,1.0]"], "task.torques"),
    (["agent=q_egreedy"], [*ACROBOT_V1, "task.episode_steps=-5"], "task.episode_steps=-5"),
    (["agent=q_egreedy"], [*CARTPOLE, "task.angle_bins=1"], "task.angle_bins=1"),
    (["agent=q_egreedy"], [*CARTPOLE, "task.position_bins=1"], "task.position_bins=1"),
    (["agent=q_egreedy"], [*CARTPOLE, "task.forces=[]"], "task.forces"),
    (["agent=q_egreedy"], [*CARTPOLE, "task.forces=[0.0,0.0]"], "task.forces"),
    (["agent=q_egreedy"], [*CARTPOLE, "task.episode_steps=-1"], "task.episode_steps=-1"),
    (["agent=ls"], ACROBOT_V1, "cannot run on task"),
]


@pytest.mark.parametrize(("condition", "problem", "message"), BAD_OVERRIDES)
def test_bad_override_is_refused_naming_it(config, condition, problem, message):
    with pytest.raises(ConfigError) as error:
        Plan(small(config, condition, problem), "smoke")
    assert message in str(error.value)
    assert "probe" in str(error.value)  # names the condition or problem too


BAD_NAMES = ["has space", "semi;colon", "dollar$x", "dots..up", "../escape", "-flag", "a=b"]


@pytest.mark.parametrize("name", BAD_NAMES)
def test_bad_condition_name_is_refused(config, schema, name):
    bad = small(config, ["agent=ls"])
    bad["experiments"]["bandit"]["conditions"] = {name: ["agent=ls"]}
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)
    with pytest.raises(ConfigError, match="not allowed"):
        Plan(bad, "smoke", validate=False)


@pytest.mark.parametrize(
    ("path", "value"),
    [
        (("experiments", "bandit", "scales", "smoke", "trials"), 0),
        (("experiments", "bandit", "scales", "smoke", "trials"), -3),
        (("experiments", "bandit", "seed"), -1),
        (("scale",), "huge"),
        (("experiments", "bandit", "conditions", "ls"), ["agent=ls; rm -rf /"]),
    ],
)
def test_schema_refuses_bad_values(config, schema, path, value):
    bad = copy.deepcopy(config)
    node = bad
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)


def test_plan_refuses_an_unknown_analysis(config):
    """The analyses are the tasks' declarations (lsq.registry), so the plan checks them,
    not the schema (tests/test_registry.py: a renamed one is named with its new name)."""
    bad = copy.deepcopy(config)
    bad["experiments"]["bandit"]["analysis"] = "unknown"
    with pytest.raises(ConfigError, match="experiment 'bandit': analysis='unknown' is not one"):
        Plan(bad, "smoke", validate=False)


def test_shipped_config_is_valid(config, schema, tmp_path):
    jsonschema.validate(config, schema)
    cache = tmp_path / "valid.json"
    for scale in ("smoke", "quick", "paper"):
        assert Plan(config, scale, cache=cache).chunks


def test_an_experiment_with_a_null_size_does_not_run_at_that_scale(config, schema):
    """A worked example the paper scale leaves out: ``scales.paper: null``."""
    config = copy.deepcopy(config)
    config["experiments"]["gym_cartpole"]["scales"]["paper"] = None
    jsonschema.validate(config, schema)
    paper = Plan(config, "paper", validate=False)
    assert "gym_cartpole" not in paper.experiments and "gym_cartpole" in paper.not_run
    assert not [c for c in paper.chunks if c.experiment == "gym_cartpole"]
    assert "gym_cartpole" in Plan(config, "quick", validate=False).experiments
    # a claim that reads it is refused at that scale, naming both
    claim = next(iter(config["claims"]))
    config["claims"][claim]["experiments"].append("gym_cartpole")
    with pytest.raises(ConfigError, match=rf"claim '{claim}' reads \['gym_cartpole'\].*paper"):
        Plan(config, "paper", validate=False)
    # a size that is neither null nor a size is still refused by the schema
    config["experiments"]["gym_cartpole"]["scales"]["paper"] = 20
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(config, schema)


def test_recorded_configs_are_valid(schema, tmp_path):
    """The configs docs/data records for a study (copied over config.yaml to rerun it)
    stay runnable: the schema and the plan accept them (a renamed judge would not)."""
    from pathlib import Path

    import yaml

    recorded = sorted((Path(__file__).resolve().parents[1] / "docs" / "data").glob("config_*.yaml"))
    assert recorded
    for path in recorded:
        config = yaml.safe_load(path.read_text())
        jsonschema.validate(config, schema)
        assert Plan(config, config.get("scale", "paper"), cache=tmp_path / "valid.json").chunks


def test_validation_cache_does_not_hide_a_new_error(config, tmp_path):
    cache = tmp_path / "valid.json"
    Plan(small(config, ["agent=ls"]), "smoke", cache=cache)
    with pytest.raises(ConfigError, match="agent.epsilon=3"):
        Plan(small(config, ["agent=epsilon_greedy", "agent.epsilon=3"]), "smoke", cache=cache)


def test_unknown_top_level_key_is_refused(config, schema):
    bad = dict(config, experimentz={})
    with pytest.raises(jsonschema.ValidationError, match="experimentz"):
        jsonschema.validate(bad, schema)


def test_trial_app_names_a_mistyped_key(tmp_path):
    out = tmp_path / "t.parquet"
    result = subprocess.run(
        [sys.executable, "-m", "lsq.run.trial", "agent=ls", "agent.refrence=pool", f"output={out}"],
        capture_output=True,
        text=True,
    )
    assert result.returncode != 0
    assert "refrence" in result.stderr + result.stdout
    assert not out.exists()


def test_trial_app_names_a_value_out_of_range(tmp_path):
    out = tmp_path / "t.parquet"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "lsq.run.trial",
            "agent=epsilon_greedy",
            "agent.epsilon=2",
            f"output={out}",
        ],
        capture_output=True,
        text=True,
    )
    assert result.returncode != 0
    assert "agent.epsilon=2" in result.stderr + result.stdout
    assert not out.exists() and not out.with_suffix(".yaml").exists()


def test_validation_shortcut_composes_what_hydra_composes(config):
    """The plan's validation reuses each group selection's config (lsq.run.config.composer with
    reuse_groups); it must give Hydra's config for every condition and every problem."""
    from omegaconf import OmegaConf

    from lsq.run.config import composer

    plan = Plan(config, "smoke", validate=False)
    lists = []
    for experiment in plan.experiments.values():
        first_problem, first_condition = next(iter(experiment.problems)), None
        for condition in experiment.conditions:
            for selection in plan.selection_for_validation(experiment, condition):
                lists.append(experiment.overrides(first_problem, condition, selection))
                first_condition = first_condition or (condition, selection)
        for problem in experiment.problems:
            lists.append(experiment.overrides(problem, *first_condition))
    with composer(reuse_groups=True) as fast:
        quick = [OmegaConf.to_container(fast(o)) for o in lists]
    with composer() as full:
        assert [OmegaConf.to_container(full(o)) for o in lists] == quick


def test_validation_shortcut_keeps_hydras_errors(config):
    from lsq.run.config import composer

    with composer(reuse_groups=True) as fast, pytest.raises(Exception, match="refrence"):
        fast(["task=bandit", "agent=ls", "agent.refrence=pool"])


def test_every_shipped_experiment_has_a_seed_of_its_own(config):
    # a seed shared by two experiments would give them the same random first episodes
    # and exploration streams: not independent samples, and a tuning seed reused in
    # evaluation
    seeds = [spec["seed"] for spec in config["experiments"].values()]
    assert len(seeds) == len(set(seeds)), sorted(s for s in seeds if seeds.count(s) > 1)
