"""Equal tuning: the plan's checks of a tuning experiment, and the selection rule."""

from __future__ import annotations

import copy

import pandas as pd
import pytest
import yaml

from lsq.run import tuning
from lsq.run.plan import Plan
from lsq.validation import ConfigError


def tuning_config(config: dict, **change) -> dict:
    """The shipped config with ``change`` applied to swing_tuning's ``tuning`` block."""
    config = copy.deepcopy(config)
    config["experiments"]["swing_tuning"]["tuning"].update(change)
    return config


def test_every_group_tries_the_same_number_of_configurations(config):
    plan = Plan(config, "smoke", validate=False)
    groups = plan.experiments["swing_tuning"].tuning_groups
    assert set(groups) == {"q_egreedy", "q_softmax", "ls_q", "ucb_q"}
    assert len({len(names) for names in groups.values()}) == 1
    bad = tuning_config(config)
    bad["experiments"]["swing_tuning"]["tuning"]["groups"]["ucb_q"]["grid"] = {
        "agent.normalize": ["global", "per_state"]
    }
    with pytest.raises(ConfigError, match="same number of configurations"):
        Plan(bad, "smoke", validate=False)


def test_a_selection_rule_naming_no_summary_is_refused(config):
    with pytest.raises(ConfigError, match="tuning.select.metric='learning_rewrd'"):
        Plan(tuning_config(config, select={"metric": "learning_rewrd"}), "smoke", validate=False)


def test_an_empty_grid_axis_is_refused(config):
    bad = tuning_config(config)
    bad["experiments"]["swing_tuning"]["tuning"]["groups"]["q_egreedy"]["grid"]["agent.alpha"] = []
    with pytest.raises(ConfigError, match="empty grid axis"):
        Plan(bad, "smoke", validate=False)


def test_a_tuned_condition_must_name_a_tuning_group(config):
    bad = copy.deepcopy(config)
    bad["experiments"]["swing"]["conditions"]["ls_q_tuned"] = {
        "tuned": "swing_tuning",
        "group": "ls_qq",
    }
    with pytest.raises(ConfigError, match="group='ls_qq' is not a tuning group"):
        Plan(bad, "smoke", validate=False)
    bad["experiments"]["swing"]["conditions"]["ls_q_tuned"] = {"tuned": "swing", "group": "ls_q"}
    with pytest.raises(ConfigError, match="tuned='swing' is not a tuning experiment"):
        Plan(bad, "smoke", validate=False)


def test_tuning_seeds_are_disjoint_from_evaluation_seeds(config):
    bad = copy.deepcopy(config)
    bad["experiments"]["swing_tuning"]["seed"] = bad["experiments"]["swing"]["seed"]
    with pytest.raises(ConfigError, match="tuning trials must be disjoint"):
        Plan(bad, "smoke", validate=False)


def test_a_bad_candidate_is_refused_at_validation(config):
    """Every candidate is composed before any job, since any of them may be selected."""
    bad = copy.deepcopy(config)
    bad["experiments"] = {e: bad["experiments"][e] for e in ("swing", "swing_tuning")}
    bad["claims"] = {}
    groups = bad["experiments"]["swing_tuning"]["tuning"]["groups"]
    groups["ls_q"]["candidates"]["td_sign_alpha0.3"] = ["agent.table=td_sgn"]
    with pytest.raises(ConfigError, match="td_sgn"):
        Plan(bad, "smoke")


def test_tuned_overrides_come_from_the_selection(config):
    plan = Plan(config, "smoke", validate=False)
    chunk = next(c for c in plan.experiments["swing"].chunks() if c.condition == "ls_q_tuned")
    with pytest.raises(ValueError, match="need that experiment.s selection"):
        plan.trial_overrides(chunk)
    chosen = ["agent=ls_q", "agent.normalize=aspiration", "agent.alpha=0.3"]
    overrides = plan.trial_overrides(chunk, {"ls_q": chosen})
    assert overrides[-9:-6] == chosen  # before the labels, seed and trial range
    assert plan.tuning_of(chunk) == "swing_tuning"
    assert "ls_q_tuned" not in {plan.task_chunk("swing").condition}


def trials_table(values: dict[str, list[float]]) -> pd.DataFrame:
    return pd.DataFrame(
        [
            {"problem": "default", "condition": c, "trial": i, "learning_reward": v}
            for c, vs in values.items()
            for i, v in enumerate(vs)
        ]
    )


def test_selection_takes_the_best_mean_and_the_first_of_ties():
    table = trials_table({"a.x": [1.0, 3.0], "a.y": [2.0, 4.0], "b.x": [5.0, 5.0], "b.y": [5.0]})
    groups = {"a": {"a.x": ["p=1"], "a.y": ["p=2"]}, "b": {"b.x": ["q=1"], "b.y": ["q=2"]}}
    chosen = tuning.select(table, groups, "learning_reward", lower=False)
    assert chosen["a"]["selected"] == "a.y" and chosen["a"]["overrides"] == ["p=2"]
    assert chosen["b"]["selected"] == "b.x"  # 5.0 = 5.0: the first listed
    assert [c["mean"] for c in chosen["a"]["candidates"]] == [2.0, 3.0]
    lower = tuning.select(table, groups, "learning_reward", lower=True)
    assert lower["a"]["selected"] == "a.x"


def test_selection_refuses_a_candidate_without_trials():
    table = trials_table({"a.x": [1.0]})
    with pytest.raises(ValueError, match="'a.y' has no trials"):
        tuning.select(table, {"a": {"a.x": [], "a.y": []}}, "learning_reward", lower=False)


def test_selection_file_round_trip(tmp_path):
    table = trials_table({"a.x": [1.0], "a.y": [2.0]})
    path = tmp_path / "trials.csv"
    table.to_csv(path, index=False)
    spec = {
        "experiment": "t",
        "analysis": "swing",
        "metric": "learning_reward",
        "groups": {"a": {"a.x": ["p=1"], "a.y": ["p=2"]}},
    }
    out = tmp_path / "t.yaml"
    import json

    tuning.main(["--trials", str(path), "--spec", json.dumps(spec), "--output", str(out)])
    assert tuning.read_selection(out) == {"a": ["p=2"]}
    document = yaml.safe_load(out.read_text())
    assert document["rule"]["better"] == "higher"
    assert "&id" not in out.read_text()  # no YAML aliases: readable by hand
    with pytest.raises(SystemExit):
        tuning.main(
            ["--trials", str(path), "--spec", json.dumps({**spec, "metric": "nope"}),
             "--output", str(tmp_path / "bad.yaml")]
        )  # fmt: skip
    assert not (tmp_path / "bad.yaml").exists()


def test_no_group_counts_two_readings_that_act_alike(config):
    # UCB-Q's normalize=aspiration acts exactly as global (test_td_agents): a group holding
    # both, otherwise equal, would try fewer configurations than it claims.
    plan = Plan(config, "smoke", validate=False)
    experiment = plan.experiments["swing_tuning"]
    for group, names in experiment.tuning_groups.items():
        resolved = []
        for name in names:
            overrides = sorted(experiment.conditions[name])
            if group == "ucb_q":
                overrides = [o.replace("normalize=aspiration", "normalize=global")
                             for o in overrides]  # fmt: skip
            resolved.append(tuple(overrides))
        assert len(set(resolved)) == len(resolved), group


def test_criterion_5_runs_the_tuned_epsilon_greedy_selection(config):
    plan = Plan(config, "smoke", validate=False)
    assert plan.calibration_tuning("swing") == "swing_tuning"
    selection = {"q_egreedy": ["agent=q_egreedy", "agent.epsilon=0.05", "agent.alpha=0.3"]}
    assert plan.calibration_agent("swing", selection) == {"epsilon": 0.05, "alpha": 0.3}
    with pytest.raises(ValueError, match="needs 'swing_tuning'"):
        plan.calibration_agent("swing", None)
    wrong = {"q_egreedy": ["agent=ls_q", "agent.alpha=0.3"]}
    with pytest.raises(ConfigError, match="criterion 5 is epsilon-greedy"):
        plan.calibration_agent("swing", wrong)
    untuned = copy.deepcopy(config)
    untuned["experiments"]["swing"]["calibration_agent"] = "q_egreedy"
    plan = Plan(untuned, "smoke", validate=False)
    assert plan.calibration_tuning("swing") is None
    assert plan.calibration_agent("swing") == {}  # the condition's defaults
    del untuned["experiments"]["swing"]["calibration_agent"]
    assert Plan(untuned, "smoke", validate=False).calibration_agent("swing") is None


def test_criterion_5_reads_the_experiments_own_trials_of_its_calibration_agent(config):
    """The calibration judges criterion 5 on the experiment's trials of its
    calibration_agent, on the experiment's seed; none without a calibration_agent."""
    plan = Plan(config, "smoke", validate=False)
    assert plan.calibration_trials("swing") == {
        "experiment": "swing",
        "condition": "q_egreedy_tuned",
        "seed": config["experiments"]["swing"]["seed"],
    }
    without = copy.deepcopy(config)
    del without["experiments"]["swing"]["calibration_agent"]
    assert Plan(without, "smoke", validate=False).calibration_trials("swing") is None


def test_a_calibration_agent_that_is_not_a_condition_is_refused(config):
    bad = copy.deepcopy(config)
    bad["experiments"]["swing"]["calibration_agent"] = "q_egredy_tuned"
    with pytest.raises(ConfigError, match="calibration_agent='q_egredy_tuned' is not one of"):
        Plan(bad, "smoke", validate=False)


def test_criterion_5_defaults_are_the_epsilon_greedy_agents():
    # calibrate --agent fills what a calibration_agent leaves out from CRITERION_5_AGENT: so
    # an untuned q_egreedy condition means the agent's own defaults
    from lsq.studies.swing_calibration import CRITERION_5_AGENT
    from lsq.td.config import QEpsilonGreedyConfig

    defaults = QEpsilonGreedyConfig()
    assert {k: getattr(defaults, k) for k in CRITERION_5_AGENT} == CRITERION_5_AGENT


def test_stacked_tuning_runs_each_group_in_one_job(config):
    """tuning.stack: one job per group (stack-NNN), every candidate in exactly one job."""
    grouped = tuning_config(config, stack=True)
    experiment = Plan(grouped, "paper", validate=False).experiments["swing_tuning"]
    assert experiment.stacks_tuning
    chunks = experiment.chunks()
    assert [c.condition for c in chunks] == [f"stack-{g:03d}" for g in range(4)]
    for chunk, names in zip(chunks, experiment.tuning_groups.values(), strict=True):
        assert chunk.conditions == tuple(names) and chunk.batched
    flat = tuning_config(config, stack=False)
    plain = Plan(flat, "paper", validate=False).experiments["swing_tuning"].chunks()
    assert sorted(c.condition for c in plain) == sorted(experiment.conditions)
    assert not any(c.batched for c in plain)


def test_a_stacked_job_has_each_candidates_overrides(config):
    plan = Plan(tuning_config(config, stack=True), "smoke", validate=False)
    chunk = plan.chunk("swing_tuning", "default", "stack-000", "chunk-000")
    overrides = plan.problem_overrides(chunk)
    names = plan.experiments["swing_tuning"].tuning_groups["q_egreedy"]
    conditions = [next(o for o in ov if o.startswith("condition=")) for ov in overrides]
    assert conditions == [f"condition={name}" for name in names]
    alone = tuning_config(config, stack=False)
    single = Plan(alone, "smoke", validate=False)
    for name, mine in zip(names, overrides, strict=True):
        assert mine == single.trial_overrides(
            single.chunk("swing_tuning", "default", name, "chunk-000")
        )
    with pytest.raises(ValueError, match="several problems or conditions"):
        plan.trial_overrides(chunk)


def test_a_condition_may_not_take_a_stack_directory_name(config):
    bad = copy.deepcopy(config)
    bad["experiments"]["swing"]["conditions"]["stack-001"] = ["agent=q_egreedy"]
    with pytest.raises(ConfigError, match="'stack-001' is not allowed"):
        Plan(bad, "smoke", validate=False)


def test_a_stack_of_all_runs_every_condition_in_one_job_that_waits_for_the_tuning(config):
    """``stack: all``: one job of every condition, each with the overrides it has alone,
    waiting for the one tuning its tuned conditions take; two tunings are refused."""
    stacked = Plan(stacked_config(config, "swing", "smoke", "all"), "smoke", validate=False)
    alone = Plan(stacked_config(config, "swing", "smoke", False), "smoke", validate=False)
    experiment = stacked.experiments["swing"]
    [chunk] = experiment.chunks()
    assert (chunk.condition, chunk.conditions) == ("stack-000", tuple(experiment.conditions))
    assert stacked.tuning_of(chunk) == "swing_tuning"
    selection = {group: [f"agent={group}"] for group in ("q_egreedy", "q_softmax", "ls_q", "ucb_q")}
    assert stacked.problem_overrides(chunk, selection) == [
        alone.trial_overrides(alone.chunk("swing", "default", name, "chunk-000"), selection)
        for name in chunk.conditions
    ]
    two = stacked_config(config, "swing", "smoke", "all")
    two["experiments"]["swing"]["conditions"]["q_egreedy_cartpole"] = {
        "tuned": "cartpole_tuning", "group": "q_egreedy"
    }  # fmt: skip
    with pytest.raises(
        ConfigError,
        match=r"experiments.swing: stack: all .* not \['cartpole_tuning', 'swing_tuning'\]",
    ):
        Plan(two, "smoke", validate=False).experiments["swing"].chunks()


def test_a_tuning_stack_of_all_runs_every_groups_candidates_in_one_job(config):
    plan = Plan(tuning_config(config, stack="all"), "smoke", validate=False)
    experiment = plan.experiments["swing_tuning"]
    [chunk] = experiment.chunks()
    every = tuple(c for names in experiment.tuning_groups.values() for c in names)
    assert (chunk.condition, chunk.conditions) == ("stack-000", every) and len(every) == 24
    single = Plan(tuning_config(config, stack=False), "smoke", validate=False)
    assert plan.problem_overrides(chunk) == [
        single.trial_overrides(single.chunk("swing_tuning", "default", name, "chunk-000"))
        for name in every
    ]


def test_a_tuning_stack_must_be_a_boolean_or_all(config, schema):
    import jsonschema

    with pytest.raises(jsonschema.ValidationError) as error:
        jsonschema.validate(tuning_config(config, stack="groups"), schema)
    assert list(error.value.absolute_path)[-1] == "stack"
    jsonschema.validate(tuning_config(config, stack="all"), schema)  # the one word it takes


def stacked_config(config: dict, experiment: str, scale: str, stack: bool) -> dict:
    """The shipped config with ``stack`` set on one experiment's size at one scale."""
    config = copy.deepcopy(config)
    config["experiments"][experiment]["scales"][scale]["stack"] = stack
    return config


def test_a_stacked_scale_runs_the_untuned_and_each_tunings_conditions_together(config):
    """A size's stack: one job for the untuned conditions, one per tuning experiment for
    the tuned ones, each with the overrides it has alone; the tuned stack waits for its
    tuning, the untuned one (the calibration's task) for nothing."""
    stacked = Plan(stacked_config(config, "swing", "smoke", True), "smoke", validate=False)
    alone = Plan(stacked_config(config, "swing", "smoke", False), "smoke", validate=False)
    experiment = stacked.experiments["swing"]
    untuned = tuple(c for c in experiment.conditions if c not in experiment.tuned)
    tuned = tuple(experiment.tuned)
    chunks = experiment.chunks()
    assert [(c.condition, c.conditions) for c in chunks] == [
        ("stack-000", untuned),
        ("stack-001", tuned),
    ]
    assert all(c.batched for c in chunks)
    assert [stacked.tuning_of(c) for c in chunks] == [None, "swing_tuning"]
    assert stacked.task_chunk("swing") == chunks[0]
    selection = {group: [f"agent={group}"] for group in ("q_egreedy", "q_softmax", "ls_q", "ucb_q")}
    for chunk in chunks:
        overrides = stacked.problem_overrides(chunk, selection)
        assert overrides == [
            alone.trial_overrides(alone.chunk("swing", "default", name, "chunk-000"), selection)
            for name in chunk.conditions
        ]
    assert not any(c.batched for c in alone.experiments["swing"].chunks())


def test_a_stack_of_one_condition_keeps_its_name(config):
    # acrobot_v1_tuning's stacks are its groups; a stacked scale of the negative control
    # (four untuned conditions) is one stack, and of a one-condition experiment no stack
    bad = stacked_config(config, "acrobot", "smoke", True)
    bad["experiments"]["acrobot"]["conditions"] = {"q_egreedy": ["agent=q_egreedy"]}
    chunks = Plan(bad, "smoke", validate=False).experiments["acrobot"].chunks()
    assert [(c.condition, c.batched) for c in chunks] == [("q_egreedy", False)]


def test_a_sizes_stack_must_be_a_boolean_or_all(config, schema):
    import jsonschema

    with pytest.raises(jsonschema.ValidationError) as error:
        jsonschema.validate(stacked_config(config, "swing", "quick", "yes"), schema)
    assert list(error.value.absolute_path)[-2:] == ["quick", "stack"]
    jsonschema.validate(stacked_config(config, "swing", "quick", "all"), schema)
