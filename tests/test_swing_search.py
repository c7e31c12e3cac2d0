"""The calibration search: its spec is validated, candidates are ranked, stages stop early."""

import json
import subprocess
import sys
from dataclasses import replace

import pytest

from lsq.studies import swing_search as search
from lsq.validation import ConfigError


def test_grid_expands_and_single_candidates_pass_through():
    grid = {"servo_torque_limit": [0.4, 0.5], "bar_damping": [0.002, 0.004]}
    spec = {"candidates": [{"grid": grid}, {"joint_damping": 0.01}]}
    items = search.candidates(spec)
    assert len(items) == 5 and items[-1] == {"joint_damping": 0.01}
    assert {"servo_torque_limit": 0.5, "bar_damping": 0.002} in items


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ({"candidates": [{"grid": {"bar_mass": [1.0]}}]}, "unknown parameter 'bar_mass'"),
        ({"candidates": [{"integrator": "Euler"}]}, "unknown parameter 'integrator'"),
        ({"candidates": [{"state_angle": "hips"}]}, "state_angle='hips' is not one of"),
        ({"candidates": [{"include_posture": 1}]}, "include_posture=1 is not one of"),
        ({"candidates": [{"grid": {"servo_kp": []}}]}, "servo_kp has an empty range"),
        ({"candidates": [{"hip_targets_deg": []}]}, "hip_targets_deg has an empty list"),
        ({"candidates": [{"servo_torque_limit": 5.0}]}, "servo_torque_limit=5.0 is out of range"),
        ({"candidates": []}, "candidates is empty"),
        ({"candidates": [{"arm_mass": 0.2}], "seeds": [1]}, "unknown key"),
    ],
)
def test_bad_specs_are_refused_naming_the_key(spec, message):
    with pytest.raises(ConfigError, match=message):
        search.candidates(spec)


def test_command_refuses_an_unknown_knob_before_running_anything(tmp_path):
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({"candidates": [{"grid": {"gravity": [9.81]}}]}))
    out = tmp_path / "search.csv"
    result = subprocess.run(
        [sys.executable, "-m", "lsq.studies.swing_search", "--spec", str(spec), "--out", str(out)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode != 0 and "gravity" in result.stderr
    assert not out.exists()


def test_distance_is_zero_for_today_and_grows_with_the_change():
    today = search.today_domain()  # the domain before the search (giant_swing_hard)
    assert (today.servo_torque_limit, today.integrator) == (0.4, "implicitfast")
    assert search.distance(today) == 0
    near = search.distance(replace(today, servo_torque_limit=0.5))
    far = search.distance(replace(today, servo_torque_limit=0.8))
    assert 0 < near < far
    two = search.distance(replace(today, servo_torque_limit=0.5, bar_damping=0.004))
    assert two > near
    assert search.distance(replace(today, hip_targets_deg=[-90.0, 0.0, 90.0])) == 0.5
    # the physics step is the base of a search, not a knob
    assert search.distance(replace(today, timestep=0.02, integrator="RK4")) == 0


def test_pick_prefers_passing_then_closest_else_the_best_screened_at_the_furthest_stage():
    rows = [
        {"changes": "a", "distance": 0.1, "stage": 2, "passed": False},
        {"changes": "b", "distance": 0.9, "stage": 3, "passed": True},
        {"changes": "c", "distance": 0.5, "stage": 3, "passed": True},
        {"changes": "d", "distance": 0.2, "stage": 3, "passed": False},
    ]
    assert search.pick(rows)["changes"] == "c"
    failing = [dict(r, passed=False) for r in rows]
    assert search.pick(failing)["changes"] == "d"  # the closest of those at stage 3
    screened = [
        {"changes": "today", "distance": 0.0, "stage": 2, "passed": False,
         "step_converged": "True", "screen_giant_swing": 0.0, "screen_rotating": 0.01},
        {"changes": "strong", "distance": 1.1, "stage": 2, "passed": False,
         "step_converged": "False", "screen_giant_swing": 0.0, "screen_rotating": 0.3},
        {"changes": "medium", "distance": 0.7, "stage": 2, "passed": False,
         "step_converged": "True", "screen_giant_swing": 0.0, "screen_rotating": 0.12},
        {"changes": "spins", "distance": 0.2, "stage": 1, "passed": False},
    ]  # fmt: skip
    assert search.pick(screened)["changes"] == "medium"  # converged, rotates the most


def test_a_search_tables_every_candidate_and_stops_at_the_first_failed_stage(tmp_path):
    # 1.5 N m servos: random actions spin the robot round (docs/giant_swing.md), so the
    # criterion-2 screen fails and nothing more is run; short episodes keep it cheap.
    spec = {"base": {"episode_steps": 200},
            "candidates": [{"servo_torque_limit": 1.5}, {"servo_torque_limit": 0.4}]}  # fmt: skip
    out = tmp_path / "search.csv"
    rows = search.run(spec, out, log=lambda line: None, screen_random=20, screen_trials=2,
                      screen_episodes=2)  # fmt: skip
    assert [r["stage"] for r in rows] == [1, 2]
    assert rows[0]["failed"] == "2 (screen)" and rows[0]["random_no_rotation"] < 0.9
    assert rows[1]["failed"] == "5 (screen)" and rows[1]["random_no_rotation"] >= 0.9
    lines = out.read_text().splitlines()
    assert len(lines) == 3 and lines[0].startswith("candidate,changes")
    # Run again: the candidates already tabled are not run again.
    again = search.run(spec, out, log=lambda line: None, screen_random=20)
    assert len(again) == 2 and len(out.read_text().splitlines()) == 3


def test_the_baselines_parameters_are_knobs_too():
    items = search.candidates({"candidates": [{"agent.gamma": 0.95, "servo_torque_limit": 0.8}]})
    assert items == [{"agent.gamma": 0.95, "servo_torque_limit": 0.8}]
    with pytest.raises(ConfigError, match=r"agent.gamma=1.5 is out of range"):
        search.candidates({"candidates": [{"agent.gamma": 1.5}]})
    assert search.distance(search.today_domain(), agent={"gamma": 0.9}) == 0
    assert search.distance(search.today_domain(), agent={"gamma": 0.99}) > 0


def test_today_has_one_source_the_hard_variants_config():
    """today_domain() is read from config/hydra/task/giant_swing_hard.yaml, not restated: the search
    builds no GiantSwingTaskConfig of its own values (a restated knob could drift from the
    variant's), and today_domain() is the variant as the pipeline composes it."""
    import ast
    import inspect

    from lsq.run import config as lsq_config

    tree = ast.parse(inspect.getsource(search))
    restated = [
        node.lineno
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and getattr(node.func, "id", None) == "GiantSwingTaskConfig"
        and (node.args or node.keywords)
    ]
    assert not restated, f"lsq/studies/swing_search.py restates a task at lines {restated}"
    lsq_config.register()
    with lsq_config.composer() as compose:
        hard = lsq_config.to_trial(compose(["task=giant_swing_hard", "agent=q_egreedy"])).task
    assert hard == search.today_domain() and search.TODAY_TASK == "giant_swing_hard"


def test_today_is_the_hard_domain_in_every_knob():
    """The search's distances are from the domain before the search (giant_swing_hard), in
    every knob and choice: not from GiantSwingTaskConfig's defaults, which the passes move
    (the third moved state_angle and include_posture, which TODAY had not pinned)."""
    from tests.test_swing_config import HARD

    for key in [*search.CHOICES, *(k for k in search.KNOBS if not k.startswith("agent."))]:
        assert getattr(search.today_domain(), key) == HARD[key], key


# The fifth pass: each candidate domain's own replica of the equal tuning picks criterion 5's
# agent, and criterion 5 pools its trials over several seeds.
FIFTH = {"grid": {"agent.epsilon": [0.05, 0.2]}, "trials": 2, "episodes": 3}


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ({"tuning": {"grid": {}}}, "tuning.grid is empty"),
        ({"tuning": {"grid": {"servo_kp": [1.0]}}}, "tuning.grid key 'servo_kp' is not one of"),
        ({"tuning": {"grid": {"agent.alpha": []}}}, "tuning.grid agent.alpha has an empty"),
        ({"tuning": {"grid": {"agent.alpha": [2.0]}}}, "agent.alpha=2.0 is out of range"),
        ({"tuning": {**FIFTH, "budget": 3}}, r"tuning has unknown key\(s\) \['budget'\]"),
        ({"tuning": {**FIFTH, "trials": 0}}, "tuning.trials=0 is too small"),
        ({"tuning": {**FIFTH, "episodes": 1}}, "tuning.episodes=1 is too small"),
        ({"tuning": {**FIFTH, "metric": "reward"}}, "tuning.metric='reward' is not one of"),
        ({"tuning": {**FIFTH, "seed": "x"}}, "tuning.seed='x' is not an int"),
        ({"criterion_5_seeds": []}, "criterion_5_seeds=\\[\\] is not a list of seeds"),
        ({"criterion_5_seeds": [1.5]}, "criterion_5_seeds=\\[1.5\\] is not a list"),
        ({"pick": {"min_wilson_low": 1.5}}, r"pick.min_wilson_low=1.5 is not in \[0, 1\]"),
        ({"pick": {"wilson": 0.5}}, "pick=.* takes only min_wilson_low"),
    ],
)
def test_a_bad_fifth_pass_spec_is_refused_naming_the_key(extra, message):
    with pytest.raises(ConfigError, match=message):
        search.candidates({"candidates": [{"servo_torque_limit": 0.8}], **extra})


def test_a_candidate_may_not_set_what_the_tuning_tunes():
    spec = {"candidates": [{"agent.epsilon": 0.1}], "tuning": FIFTH}
    with pytest.raises(ConfigError, match="agent.epsilon is both a candidate's and the tuning's"):
        search.candidates(spec)
    tuning = search.tuning_spec({"tuning": FIFTH})
    assert (tuning["metric"], tuning["seed"]) == ("learning_reward", search.SEARCH_TUNING_SEED)


def test_tune_is_the_dags_rule_on_lone_runs_of_every_combination():
    """Each combination's mean is its own lone run's learning reward on the tuning seed's
    trials (the same seeds for every combination), and the pick is the best of them."""
    from lsq import seeding
    from lsq.analysis.stats import learning_mean
    from lsq.td.config import QEpsilonGreedyConfig
    from lsq.td.learn import run_chunk

    cfg = replace(search.today_domain(), episode_steps=200)
    tuning = search.tuning_spec({"tuning": FIFTH})
    out = search.tune(cfg, tuning, agent={"gamma": 0.95})
    task = replace(cfg, episodes=3, episode_steps=1000, random_episodes=1, greedy_evaluations=0)
    seeds = seeding.trial_seeds(tuning["seed"], 0, 2)
    alone = []
    for epsilon in (0.05, 0.2):
        table = run_chunk(task, QEpsilonGreedyConfig(epsilon=epsilon, gamma=0.95), seeds, [0, 1])
        alone.append(round(float(learning_mean("reward")(table).mean()), 2))
    assert [m["learning_reward"] for m in out["means"]] == alone
    assert alone[0] != alone[1]
    assert out["selected"] == {"gamma": 0.95, "epsilon": (0.05, 0.2)[alone.index(max(alone))]}


def test_criterion_5_pools_the_seeds_trials():
    one = {"seed": 1, "first_trial": 0, "episodes": 100, "agent": {}, "final_reward": 200.0,
           "giant_swing_at_end_per_trial": [1.0, 0.0, 1.0],
           "first_giant_swing_episode_per_trial": [4.0, 101.0, 9.0]}  # fmt: skip
    two = {**one, "seed": 2, "final_reward": 100.0,
           "giant_swing_at_end_per_trial": [1.0, 1.0],
           "first_giant_swing_episode_per_trial": [6.0, 7.0]}  # fmt: skip
    pooled = search.pooled_learnability([one, two])
    assert pooled["trials"] == 5 and pooled["seed"] == [1, 2]
    assert pooled["giant_swing_at_end"] == pytest.approx(0.8)
    assert pooled["median_first_giant_swing_episode"] == 7.0
    assert pooled["giant_swing_at_end_ci"] == pytest.approx((0.376, 0.964), abs=1e-3)
    assert pooled["final_reward"] == 150.0
    assert not pooled["passed"]  # 5 trials: criterion 5 asks for at least 20
    full = {"giant_swing_at_end_per_trial": [1.0] * 20,
            "first_giant_swing_episode_per_trial": [5.0] * 20}  # fmt: skip
    many = search.pooled_learnability([{**one, **full}])
    assert many["passed"] and many["giant_swing_at_end"] == 1.0


def test_pick_with_a_wilson_bound_skips_a_pass_on_too_few_trials():
    rows = [
        {"changes": "near", "distance": 0.1, "stage": 3, "passed": True,
         "giant_swing_at_end_ci_low": 0.41},
        {"changes": "far", "distance": 0.9, "stage": 3, "passed": True,
         "giant_swing_at_end_ci_low": 0.55},
    ]  # fmt: skip
    assert search.pick(rows)["changes"] == "near"
    assert search.pick(rows, min_wilson_low=0.5)["changes"] == "far"


def test_a_shard_runs_its_candidates_numbered_as_in_the_spec(tmp_path):
    # shard 1 of 2 runs only the second (1.5 N m: it fails the criterion-2 screen at once)
    spec = {"base": {"episode_steps": 200},
            "candidates": [{"servo_torque_limit": 0.4}, {"servo_torque_limit": 1.5}]}  # fmt: skip
    rows = search.run(spec, tmp_path / "s.csv", log=lambda line: None, shard=(1, 2),
                      screen_random=20)  # fmt: skip
    assert [(r["candidate"], r["changes"], r["stage"]) for r in rows] == [
        (1, '{"servo_torque_limit": 1.5}', 1)
    ]


def test_the_fifth_pass_table_names_the_tuned_agent_and_criterion_5_by_seed(tmp_path):
    import csv

    row = {"candidate": 0, "changes": "{}", "distance": 0, "stage": 3, "passed": True,
           "failed": "", "wall_s": 1.0, "giant_swing_at_end": 0.61,
           "tuned_agent": json.dumps({"alpha": 0.3, "epsilon": 0.1, "gamma": 0.95}),
           "tuning_means": json.dumps([{"gamma": 0.95, "epsilon": 0.1, "alpha": 0.3,
                                        "learning_reward": 305.2}]),
           "giant_swing_at_end_by_seed": "[0.72, 0.5]",
           "giant_swing_at_end_ci_low": 0.5123}  # fmt: skip
    path = tmp_path / "fifth.csv"
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, search.COLUMNS, restval="")
        writer.writeheader()
        writer.writerow(row)
    header, rule, line = search.markdown(path).splitlines()
    assert header.count("|") == rule.count("|") == line.count("|") == 15
    assert "alpha 0.3, epsilon 0.1 (epsilon 0.1 alpha 0.3: 305.2)" in line
    assert "[0.72, 0.5], 0.512" in line


def test_the_search_figure_adds_criterion_5_for_a_tuned_pass(tmp_path):
    from pathlib import Path

    from PIL import Image

    data = Path(__file__).parent.parent / "docs" / "data"
    widths = {}
    for name in ("fourth", "fifth"):
        png = tmp_path / f"{name}.png"
        spec = json.loads((data / f"giant_swing_search_{name}.json").read_text())
        search.plot(data / f"giant_swing_search_{name}.csv", png, base=spec["base"])
        widths[name] = Image.open(png).size[0]
    assert widths["fifth"] == pytest.approx(1.5 * widths["fourth"], rel=0.01)  # a third panel


@pytest.mark.parametrize("shard", ["2/2", "one/2", "1"])
def test_a_bad_shard_is_refused_before_anything_runs(tmp_path, shard):
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({"candidates": [{"servo_torque_limit": 1.5}]}))
    out = tmp_path / "search.csv"
    result = subprocess.run(
        [sys.executable, "-m", "lsq.studies.swing_search", "--spec", str(spec), "--out", str(out),
         "--shard", shard],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode == 2 and f"--shard {shard!r} is not K/N" in result.stderr
    assert not out.exists()
