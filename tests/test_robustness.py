"""Robustness of the verdicts (issue 11, part 4) and the tuned claims (part 3's leftovers):
the specification effects, the holds/fails counts, the plan's refusals, several targets in
tests.csv and claim 4's gain from tuning, each on hand-built tables with known answers."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from lsq.analysis import claims, power, robustness, stats, summary
from lsq.run.plan import Plan
from lsq.validation import ConfigError
from tests.conftest import trim_claims

TRIALS = 8


def trial_table(values: dict[tuple[str, str], dict[str, list[float]]]) -> pd.DataFrame:
    """Per-trial summaries: {(problem, condition): {metric: [value per trial]}}."""
    rows = []
    for (problem, condition), metrics in values.items():
        for trial in range(TRIALS):
            row = {"problem": problem, "condition": condition, "trial": trial}
            row.update({m: v[trial] for m, v in metrics.items()})
            rows.append(row)
    return pd.DataFrame(rows)


def steps(base: float, step: float = 1.0) -> list[float]:
    """Values base, base+step, ...: every trial different (a paired shift is exact)."""
    return [base + step * i for i in range(TRIALS)]


LEARNS = steps(10.0)  # gain over random well above zero
STILL = steps(-3.5)  # centred on zero: -3.5 .. 3.5, CI reaches 0


def test_effect_is_the_variant_minus_the_better_baseline_paired_by_trial():
    trials = trial_table(
        {
            ("d", "v"): {"learning_reward": steps(150.0, 2.0), "gain_over_random": LEARNS},
            ("d", "weak"): {"learning_reward": steps(100.0, 3.0), "gain_over_random": STILL},
            # b2 has the higher mean learning reward: it is the best baseline
            ("d", "b1"): {"learning_reward": steps(120.0), "gain_over_random": LEARNS},
            ("d", "b2"): {"learning_reward": steps(140.0), "gain_over_random": LEARNS},
        }
    )
    rows = robustness.effects(trials, ["v", "weak"], ["b1", "b2"]).set_index("variant")
    assert set(rows["baseline"]) == {"b2"}
    # v - b2 per trial: 10 + i, mean 13.5; weak - b2: -40 + 2 i, mean -33
    assert rows.loc["v", "diff_mean"] == pytest.approx(13.5)
    assert rows.loc["weak", "diff_mean"] == pytest.approx(-33.0)
    assert rows.loc["v", "ci_low"] > 0 and rows.loc["weak", "ci_high"] < 0
    assert rows.loc["v", "outcome"] == robustness.BETTER
    assert rows.loc["weak", "outcome"] == robustness.WORSE
    assert bool(rows.loc["v", "learns"]) and not bool(rows.loc["weak", "learns"])
    assert (rows["test"] == "wilcoxon").all() and (rows["n"] == TRIALS).all()


def test_best_baseline_is_the_lower_mean_where_lower_is_better():
    trials = trial_table(
        {
            ("d", "v"): {"stagnant_fraction": steps(0.30, 0.01), "gain_over_random": LEARNS},
            ("d", "b1"): {"stagnant_fraction": steps(0.50, 0.01), "gain_over_random": LEARNS},
            ("d", "b2"): {"stagnant_fraction": steps(0.10, 0.01), "gain_over_random": LEARNS},
        }
    )
    row = robustness.effects(trials, ["v"], ["b1", "b2"]).iloc[0]
    assert row["baseline"] == "b2" and bool(row["lower_is_better"])
    assert row["diff_mean"] == pytest.approx(0.20)  # more stuck than the best: worse
    assert row["outcome"] == robustness.WORSE


def test_holm_correction_runs_over_the_variants_on_one_domain():
    # four variants on p0, one on p1, each a small equal shift: the raw p are the same;
    # Holm multiplies p0's by 4 (its family: the variants on p0) and leaves p1's alone
    variants = [f"v{k}" for k in range(4)]
    values = {("p0", v): {"learning_reward": steps(101.0), "gain_over_random": LEARNS}
              for v in variants}  # fmt: skip
    values[("p0", "b")] = {"learning_reward": steps(100.0), "gain_over_random": LEARNS}
    values[("p1", "v0")] = {"learning_reward": steps(101.0), "gain_over_random": LEARNS}
    values[("p1", "b")] = {"learning_reward": steps(100.0), "gain_over_random": LEARNS}
    rows = robustness.effects(trial_table(values), variants, ["b"])
    p0, p1 = rows[rows["problem"] == "p0"], rows[rows["problem"] == "p1"]
    assert len(p0) == 4 and len(p1) == 1
    assert p0["p_holm"].to_numpy() == pytest.approx(np.minimum(1.0, 4 * p0["p_value"]))
    assert p1["p_holm"].to_numpy() == pytest.approx(p1["p_value"].to_numpy())


def robust_rows(
    specs: dict[tuple[str, str], dict[str, str]], learns: set, controls: tuple = ()
) -> pd.DataFrame:
    """Robustness rows: {(problem, variant): {metric: outcome}}, learns: the specs that
    learn, controls: the problems where no baseline learns."""
    rows = []
    for (problem, variant), outcomes in specs.items():
        for metric, outcome in outcomes.items():
            rows.append(
                {
                    "problem": problem,
                    "variant": variant,
                    "metric": metric,
                    "diff_mean": 1.0,
                    "ci_low": 0.5,
                    "ci_high": 1.5,
                    "p_holm": 0.01,
                    "lower_is_better": robustness.lower_is_better(metric),
                    "outcome": outcome,
                    "learns": (problem, variant) in learns,
                    "baseline_learns": problem not in controls,
                    "n": 26,
                    "power": 0.815,
                    # a negative control's chance is not the study's: 0.99 must not count
                    "inconclusive_chance": 0.99 if problem in controls else 0.59,
                }
            )
    return pd.DataFrame(rows)


B, W, N = robustness.BETTER, robustness.WORSE, robustness.NEITHER


def test_claim_2_holds_fails_and_sorts_the_rest_by_cause():
    specs = {
        ("a", "v1"): {"learning_reward": B},  # holds
        ("a", "v2"): {"learning_reward": W},  # fails
        ("b", "v1"): {"learning_reward": N},  # inconclusive
        ("b", "v2"): {"learning_reward": B},  # better, but does not learn
        ("c", "v1"): {"learning_reward": W},  # no baseline learns on c: a negative control
        ("c", "v2"): {"learning_reward": B},
    }
    learns = {("a", "v1"), ("a", "v2"), ("b", "v1"), ("c", "v1"), ("c", "v2")}
    counts = robustness.claim_counts(robust_rows(specs, learns, controls=("c",)), "learns_faster")
    keys = ("holds", "specifications", "fails", "inconclusive", "reading_still", "baseline_still")
    assert {k: counts[k] for k in keys} == {
        "holds": 1,
        "specifications": 4,  # the control's two are not counted
        "fails": 1,
        "inconclusive": 1,
        "reading_still": 1,
        "baseline_still": 2,
    }
    assert counts["controls"] == ["c"]
    outcome = counts["table"].set_index(["problem", "variant"])["outcome"]
    assert outcome[("b", "v2")] == robustness.READING_STILL
    assert outcome[("b", "v1")] == robustness.INCONCLUSIVE
    assert outcome[("c", "v1")] == outcome[("c", "v2")] == robustness.BASELINE_STILL
    # v1 holds on a, v2 fails on a: the verdict flips with the reading (controls aside)
    assert counts["flips"] == {"holds": ["v1"], "fails": ["v2"]}
    line = summary.robustness_text(claims.Verdict("x", "", "", robustness=counts))
    assert line.startswith(
        "holds in 1 of 4 specifications, fails in 1, inconclusive in 1, the reading does "
        "not learn in 1; 2 more on negative controls, where no tuned baseline learns (c): "
        "not counted; the verdict flips with the reading: it holds with v1 and fails with v2; "
        "at 26 paired trials each counted test has power 0.81"
    )
    assert counts["inconclusive_chance"] == 0.59
    assert line.endswith(
        ", and at most a 0.59 chance of ending inconclusive whatever the true effect"
    )
    short = summary.robustness_text(claims.Verdict("x", "", "", robustness=counts), short=True)
    assert short == "1/4 hold, 1 fail; 2 controls"


def test_claim_3_needs_less_looping_and_no_worse_end():
    loops = {"stagnant_fraction": B, "greedy_stagnant": N, "giant_swing_at_end": N}
    specs = {
        ("a", "v1"): loops,  # holds
        ("a", "v2"): {**loops, "giant_swing_at_end": W},  # avoids loops by doing worse: fails
        ("a", "v3"): {**loops, "greedy_stagnant": W},  # more stuck on one measure: fails
        ("a", "v4"): {**loops, "stagnant_fraction": N},  # inconclusive
        # a task with a goal ends worse on its success rate
        ("a", "v5"): {"stagnant_fraction": B, "greedy_stagnant": N, "success_at_end": W},
    }
    learns = set(specs)
    counts = robustness.claim_counts(robust_rows(specs, learns), "avoids_stagnant_loops")
    assert (counts["holds"], counts["specifications"], counts["fails"]) == (1, 5, 3)
    line = summary.robustness_text(claims.Verdict("x", "", "", robustness=counts))
    assert line.startswith("holds in 1 of 5 specifications, fails in 3, inconclusive in 1;")


def test_family_line_sums_the_tasks_and_names_the_fragile_one():
    def counts(holds, total, fails, flips=None):
        return {"holds": holds, "specifications": total, "fails": fails, "inconclusive": 1,
                "reading_still": total - holds - fails - 1, "flips": flips}  # fmt: skip

    line = summary.family_robustness(
        [
            ("giant swing", counts(0, 24, 20)),
            (
                "Acrobot-v1",
                counts(5, 27, 10, {"holds": ["ls_q_aspiration"], "fails": ["ls_q_global"]}),
            ),
            ("cartpole swing-up", "robustness study c not in this run"),
        ]
    )
    assert line == (
        "holds in 5 of 51 specifications over the 2 tasks (giant swing 0 of 24, Acrobot-v1 "
        "5 of 27), fails in 30, inconclusive in 2, the reading does not learn in 14; on "
        "Acrobot-v1 the verdict flips with the reading: it holds with ls_q_aspiration and "
        "fails with ls_q_global"
    )
    assert summary.family_robustness([("giant swing", counts(0, 24, 20))]) == ""
    short = summary.family_robustness(
        [("giant swing", counts(0, 24, 20)), ("Acrobot-v1", counts(5, 27, 10))], short=True
    )
    assert short == "5 of 51 specifications hold over the 2 tasks"


def test_robustness_line_names_the_untestable_specifications():
    verdict = claims.Verdict("x", "", "")
    verdict.robustness = {"holds": 0, "specifications": 3, "fails": 1, "not_testable": 2}
    assert summary.robustness_text(verdict) == (
        "holds in 0 of 3 specifications, fails in 1, not testable in 2 (the variant does not learn)"
    )


def test_a_problem_where_no_baseline_learns_is_a_negative_control_in_the_rows():
    trials = trial_table(
        {
            ("d", "v"): {"learning_reward": steps(150.0, 2.0), "gain_over_random": LEARNS},
            ("d", "b"): {"learning_reward": steps(140.0), "gain_over_random": LEARNS},
            ("flat", "v"): {"learning_reward": steps(150.0, 2.0), "gain_over_random": LEARNS},
            ("flat", "b"): {"learning_reward": steps(140.0), "gain_over_random": STILL},
        }
    )
    rows = robustness.effects(trials, ["v"], ["b"]).set_index("problem")
    assert bool(rows.loc["d", "baseline_learns"]) and rows.loc["d", "baselines_learning"] == "b"
    assert not bool(rows.loc["flat", "baseline_learns"])
    # one reading per family, 8 trials: the power of the Bonferroni-level signed-rank test
    assert (rows["tests"] == 1).all()
    assert rows["power"].iloc[0] == pytest.approx(power.paired_power(8, 0.8, 0.05, 1))
    assert rows["inconclusive_chance"].iloc[0] == power.inconclusive_chance(8, 0.8, 0.05, 1)


def test_claim_1_counts_the_grid_problems_won_and_lost():
    tests = pd.DataFrame(
        {
            "problem": ["g1", "g2", "g3", "g4", "f1"],
            "metric": "regret",
            "target": "ls",
            "other": "ucb",
            "diff_mean": [-1.0, 2.0, 0.1, -3.0, -1.0],
            "ci_low": -1.0,
            "ci_high": 1.0,
            "p_holm": 0.01,
            "outcome": ["target better", "target worse", NONE, "target better", "target better"],
        }
    )
    grid, fixed = tests.iloc[:4], tests.iloc[4:]
    arms = {p: 2 for p in tests["problem"]}
    evidence = {
        "grid": claims.Evidence("grid", "bandit_grid", grid, pd.DataFrame(), pd.DataFrame(), arms),
        "b": claims.Evidence("b", "bandit", fixed, pd.DataFrame(), pd.DataFrame(), arms),
    }
    claim = {
        "judge": "bandit_target_vs_baseline",
        "experiments": ["b", "grid"],
        "target": "ls",
        "baseline": "ucb",
        "robustness": "grid",
    }
    verdict = claims.judge(claim, evidence)
    assert summary.robustness_text(verdict) == "holds in 2 of 4 specifications, fails in 1"


NONE = "no significant difference"


def test_claims_2_and_3_read_the_robustness_study():
    rows = robust_rows({("a", "v1"): {"learning_reward": W}}, {("a", "v1")})
    tests = pd.DataFrame(
        [
            {"problem": "default", "metric": m, "target": "ls_q", "other": "q",
             "diff_mean": 1.0, "ci_low": 0.5, "ci_high": 1.5, "p_holm": 0.01, "outcome": NONE}
            for m in ("learning_reward", "final_reward", "first_swing_episode")
        ]
    )  # fmt: skip
    final = pd.DataFrame(
        {"problem": "default", "condition": ["ls_q", "q"], "metric": "gain_over_random",
         "mean": 10.0, "ci_low": 5.0, "ci_high": 15.0}
    )  # fmt: skip
    evidence = {
        "s": claims.Evidence("s", "swing", tests, final, pd.DataFrame()),
        "r": claims.Evidence("r", "swing_robustness", pd.DataFrame(), pd.DataFrame(),
                             pd.DataFrame(), robustness=rows),
    }  # fmt: skip
    claim = {"judge": "learns_faster", "experiments": ["s"], "target": "ls_q",
             "baseline": "q", "robustness": "r"}  # fmt: skip
    verdict = claims.judge(claim, evidence)
    assert summary.robustness_text(verdict).startswith(
        "holds in 0 of 1 specifications, fails in 1;"
    )
    # without the study in the run, the line says so rather than vanishing
    del evidence["r"]
    assert "not in this run" in summary.robustness_text(claims.judge(claim, evidence))


# --- the plan's refusals ---------------------------------------------------------------


def robust_config(config: dict, **change) -> dict:
    config = copy.deepcopy(config)
    config["experiments"]["swing_robustness"]["robustness"].update(change)
    return config


def test_shipped_robustness_experiment_has_every_reconstruction_on_the_state_variants(config):
    paper = Plan(config, "paper", validate=False)
    experiment = paper.experiments["swing_robustness"]
    # the variants of the task's tabular state; the rotation reward, the pre-recalibration
    # domain (hard) and the hands' state are declared and run at no scale (docs/design.md,
    # "Which variants run")
    assert set(experiment.problems) == {"default", "bins6", "bins24", "no_velocity_sign"}
    declared = set(config["experiments"]["swing_robustness"]["problems"])
    assert {"reward_rotation", "hard", "hands_state"} <= declared
    spec = paper.robustness_spec("swing_robustness")
    assert len(spec["variants"]) == 9
    assert all(experiment.tuned[b][0] == "swing_tuning" for b in spec["baselines"])


def test_robustness_without_baselines_is_refused_naming_the_key(config):
    with pytest.raises(ConfigError, match=r"robustness.baselines: none given"):
        Plan(robust_config(config, baselines=[]), "smoke", validate=False)
    with pytest.raises(ConfigError, match=r"robustness.baselines: 'q_tuned' is not a condition"):
        Plan(robust_config(config, baselines=["q_tuned"]), "smoke", validate=False)


def test_an_untuned_baseline_is_refused_naming_it(config):
    bad = copy.deepcopy(config)
    spec = bad["experiments"]["acrobot_v1_robustness"]
    spec["conditions"]["q_egreedy"] = ["agent=q_egreedy"]
    spec["robustness"]["baselines"] = ["q_egreedy", "q_softmax_tuned"]
    with pytest.raises(
        ConfigError, match=r"acrobot_v1_robustness.*baselines: \['q_egreedy'\] are not tuned"
    ):
        Plan(bad, "smoke", validate=False)


def test_a_robustness_variant_that_is_not_a_condition_is_refused_naming_it(config):
    bad = copy.deepcopy(config)
    bad["experiments"]["cartpole_robustness"]["robustness"]["variants"].append("ls_q_fancy")
    with pytest.raises(ConfigError, match=r"robustness.variants: 'ls_q_fancy' is not a condition"):
        Plan(bad, "smoke", validate=False)


def test_a_declared_state_variant_with_one_bin_is_refused_before_any_job(config):
    bad = copy.deepcopy(config)
    names = ("acrobot_v1_tuning", "acrobot_v1_robustness")
    bad["experiments"] = {name: bad["experiments"][name] for name in names}
    trim_claims(bad)
    bad["experiments"]["acrobot_v1_robustness"]["problems"]["bins5"] = ["task.theta1_bins=1"]
    with pytest.raises(ConfigError, match=r"problem 'bins5'.*task.theta1_bins"):
        Plan(bad, "smoke", validate=True)


def test_shipped_standard_task_robustness_declares_its_variants(config):
    paper = Plan(config, "paper", validate=False)
    acrobot = paper.experiments["acrobot_v1_robustness"]
    cartpole = paper.experiments["cartpole_robustness"]
    assert set(acrobot.problems) == {"default", "bins5", "bins7"}
    assert set(cartpole.problems) == {
        "default", "angle_bins6", "angle_bins24", "no_velocity_sign"
    }  # fmt: skip
    for experiment, tuning in ((acrobot, "acrobot_v1_tuning"), (cartpole, "cartpole_tuning")):
        spec = paper.robustness_spec(experiment.name)
        assert spec["variants"] == paper.robustness_spec("swing_robustness")["variants"]
        assert all(experiment.tuned[b][0] == tuning for b in spec["baselines"])
        assert spec["analysis"] == experiment.name  # the task's summaries
    # every claim 2 and 3 on a standard task reads its task's study
    for claim in config["claims"].values():
        if claim.get("task") in ("Acrobot-v1", "cartpole swing-up") and claim["judge"] in (
            robustness.RULES
        ):
            study = claim["robustness"]
            assert study.startswith(claim["experiments"][0] + "_robustness"), claim


def test_a_variant_that_is_not_ls_q_is_refused_naming_it(config):
    bad = robust_config(config, variants=["ls_q_global", "q_softmax_tuned"], baselines=[
        "q_egreedy_tuned"])  # fmt: skip
    with pytest.raises(ConfigError, match=r"variants: 'q_softmax_tuned' is not an LS-Q"):
        Plan(bad, "smoke", validate=False)
    bad = copy.deepcopy(config)
    bad["experiments"]["swing_robustness"]["conditions"]["ls_q_global"] = ["agent=q_egreedy"]
    with pytest.raises(ConfigError, match=r"variants: 'ls_q_global' is not an LS-Q"):
        Plan(bad, "smoke", validate=False)


def test_a_claims_robustness_must_be_a_robustness_experiment(config):
    bad = copy.deepcopy(config)
    bad["claims"]["ls_q_learns_faster"]["robustness"] = "swing"
    with pytest.raises(ConfigError, match=r"robustness='swing' is not an experiment"):
        Plan(bad, "smoke", validate=False)


def test_a_claims_robustness_study_must_be_of_its_task(config):
    bad = copy.deepcopy(config)
    bad["claims"]["ls_q_learns_faster_acrobot_v1"]["robustness"] = "cartpole_robustness"
    with pytest.raises(
        ConfigError,
        match=r"ls_q_learns_faster_acrobot_v1.*robustness='cartpole_robustness'.*"
        r"\['cartpole_tuning'\].*\['acrobot_v1_tuning'\]",
    ):
        Plan(bad, "smoke", validate=False)


def test_a_tuning_gain_pair_must_be_a_tuned_condition(config):
    bad = copy.deepcopy(config)
    bad["claims"]["ls_q_needs_no_tuning"]["tuning_gain"]["pairs"] = {"ls_q": "q_egreedy"}
    with pytest.raises(ConfigError, match=r"'q_egreedy' is not a tuned condition"):
        Plan(bad, "smoke", validate=False)


def test_an_experiment_target_list_is_checked_entry_by_entry(config):
    bad = copy.deepcopy(config)
    bad["experiments"]["swing"]["target"] = ["ls_q", "ls_q_tunde"]
    with pytest.raises(ConfigError, match=r"target='ls_q_tunde' is not one of its conditions"):
        Plan(bad, "smoke", validate=False)


# --- several targets in tests.csv ------------------------------------------------------


def test_several_targets_each_compared_once_and_the_first_unchanged():
    rng = np.random.default_rng(1)
    trials = pd.DataFrame(
        [
            {"problem": "default", "condition": c, "trial": t,
             **{s.name: rng.normal(shift) for s in stats.SWING_SUMMARIES}}
            for c, shift in (("a", 0.0), ("a_tuned", 1.0), ("b", 2.0), ("b_tuned", 3.0))
            for t in range(10)
        ]
    )  # fmt: skip
    analysis = stats.ANALYSES["swing"]
    one = stats.tests(trials, analysis, "a")
    two = stats.tests(trials, analysis, ["a", "a_tuned"])
    pairs = set(zip(two["target"], two["other"], strict=True))
    assert ("a_tuned", "b_tuned") in pairs and ("a", "a_tuned") in pairs
    assert ("a_tuned", "a") not in pairs  # the mirrored pair is not tested twice
    assert len(two) == len(one) + len(one) // 3 * 2  # a_tuned vs b and b_tuned
    first = two[two["target"] == "a"].reset_index(drop=True)
    columns = ["problem", "metric", "other", "diff_mean", "ci_low", "ci_high", "p_value"]
    pd.testing.assert_frame_equal(first[columns], one[columns])
    # only the Holm-adjusted p grows, the family holding both targets' tests
    assert (first["p_holm"].to_numpy() >= one["p_holm"].to_numpy() - 1e-15).all()
    assert stats.targets_of("a,a_tuned") == ["a", "a_tuned"]


# --- claim 4: the gain from tuning -----------------------------------------------------


def tuning_evidence(
    ls_gain: float, q_gain: float, outcomes: tuple[str, ...] = (NONE, NONE)
) -> dict[str, claims.Evidence]:
    """Sweeps where claim 4's (b) holds (LS-Q's relative range 0.01, Q-learning's 0.5, from
    a random level of zero) and (a) too with the default ``outcomes`` (LS-Q against
    Q-learning at the two settings), and the main experiment's trials where LS-Q's tuned
    condition gains ``ls_gain`` and Q-learning's ``q_gain`` (learning reward)."""
    sweep_tests = pd.DataFrame(
        {"problem": ["s0", "s1"], "metric": "final_reward", "target": "ls_q", "other": "q",
         "outcome": list(outcomes)}
    )  # fmt: skip
    sweep_final = pd.DataFrame(
        {"problem": ["s0", "s1"] * 4, "condition": ["ls_q", "ls_q", "q", "q"] * 2,
         "metric": ["final_reward"] * 4 + ["random_reward"] * 4,
         "mean": [100.0, 99.0, 100.0, 50.0, 0.0, 0.0, 0.0, 0.0]}
    )  # fmt: skip
    noise = np.linspace(-1.0, 1.0, 10)
    main = pd.DataFrame(
        [
            {"problem": "default", "condition": c, "trial": t, "learning_reward": level + noise[t]}
            for c, level in (
                ("ls_q", 150.0), ("ls_q_tuned", 150.0 + ls_gain),
                ("q", 180.0), ("q_tuned", 180.0 + q_gain),
            )
            for t in range(10)
        ]
    )  # fmt: skip
    return {
        "sweep": claims.Evidence("sweep", "swing_sensitivity", sweep_tests, sweep_final,
                                 pd.DataFrame()),
        "swing": claims.Evidence("swing", "swing", pd.DataFrame(), pd.DataFrame(),
                                 pd.DataFrame(), trials=main),
    }  # fmt: skip


NO_TUNING = {
    "judge": "needs_no_tuning",
    "experiments": ["sweep"],
    "target": "ls_q",
    "baseline": "q",
    "tuning_gain": {
        "experiment": "swing",
        "metric": "learning_reward",
        "pairs": {"ls_q": "ls_q_tuned", "q": "q_tuned"},
    },
}


def test_tuning_gain_is_tuned_minus_default_with_a_test():
    gains = claims.tuning_gains(NO_TUNING, tuning_evidence(5.0, 20.0)).set_index("agent")
    assert gains.loc["ls_q", "gain"] == pytest.approx(5.0)
    assert gains.loc["q", "gain"] == pytest.approx(20.0)
    assert gains.loc["q", "ci_low"] > 0 and gains.loc["q", "p_value"] < 0.05


def test_claim_4_fails_its_tuning_condition_when_ls_q_gains_more():
    # LS-Q gains less from tuning than Q-learning: (a), (b), (c) hold -> replicates
    less = claims.judge(NO_TUNING, tuning_evidence(5.0, 20.0))
    assert less.verdict == claims.REPLICATES
    assert "is not shown to need more tuning" in less.summary
    # LS-Q gains significantly more: (c) fails -> only partly
    more = claims.judge(NO_TUNING, tuning_evidence(30.0, 5.0))
    assert more.verdict == claims.PARTLY
    assert "needs significantly more tuning" in more.summary
    # without tuning_gain the rule is (a) and (b) alone, as before
    plain = {k: v for k, v in NO_TUNING.items() if k != "tuning_gain"}
    assert claims.judge(plain, tuning_evidence(30.0, 5.0)).verdict == claims.REPLICATES


def test_claim_4_gives_no_credit_to_an_agent_worse_at_most_settings():
    # LS-Q significantly worse at both settings, with the narrower range and the smaller
    # gain from tuning: (b) and (c) hold but the gate is closed -> does not replicate (the
    # rule before the gate said partly)
    worse = claims.judge(NO_TUNING, tuning_evidence(5.0, 20.0, ("target worse",) * 2))
    assert worse.verdict == claims.FAILS
    assert "The gate removes the credit of (b) and (c): ls_q is significantly worse than q " in (
        worse.summary
    )
    assert "at 2 of 2 settings of sweep (at least half)" in worse.summary
    # worse at one setting of two is half: still closed
    half = claims.judge(NO_TUNING, tuning_evidence(5.0, 20.0, ("target worse", NONE)))
    assert half.verdict == claims.FAILS
    # never worse: (b) and (c) count, and (a) with them -> replicates
    assert claims.judge(NO_TUNING, tuning_evidence(5.0, 20.0)).verdict == claims.REPLICATES
    # never worse but gaining more from tuning: (a), (b) give partly
    assert claims.judge(NO_TUNING, tuning_evidence(30.0, 5.0)).verdict == claims.PARTLY


def test_claim_4_says_plainly_it_has_no_specifications():
    line = summary.robustness_text(claims.judge(NO_TUNING, tuning_evidence(5.0, 20.0)))
    assert line.startswith("no specifications of its own")
    assert "2 settings" in line and line.endswith("better at 0, worse at 0")


# --- the figure ------------------------------------------------------------------------


def test_specification_curve_sorts_the_effects_and_marks_the_choices():
    from lsq.report import figures
    from lsq.report import html as report

    rows = pd.DataFrame(
        {"problem": ["a", "a", "b", "b"], "variant": ["v1", "v2", "v1", "v2"],
         "metric": "learning_reward", "diff_mean": [3.0, -1.0, 2.0, 0.5],
         "ci_low": [2.0, -2.0, 1.0, -0.5], "ci_high": [4.0, 0.0, 3.0, 1.5],
         "p_holm": [0.01, 0.2, 0.01, 0.5], "lower_is_better": False}
    )  # fmt: skip
    fig = figures.specification_curve(rows, "learning_reward")
    top, bottom = fig.axes
    ys = (
        top.collections[1].get_offsets()[:, 1].tolist()
        + top.collections[2].get_offsets()[:, 1].tolist()
    )
    assert sorted(ys) == [-1.0, 0.5, 2.0, 3.0]
    assert [t.get_text() for t in bottom.get_yticklabels()] == ["v1", "v2", "a", "b"]
    # one dot per specification in each of its two choice rows
    assert sum(len(c.get_offsets()) for c in bottom.collections) == 2 * len(rows)
    figures.plt.close(fig)
    text = report.caption("swing_robustness", "specification_curve_learning_reward")
    assert text.startswith("Specification curve of ``learning_reward``")


def test_a_second_claims_target_in_the_same_experiment_gets_its_own_colour():
    from lsq.report import palette

    config = {
        "experiments": {
            "s": {"target": ["a", "a_tuned"], "conditions": {c: [] for c in
                  ("q", "q_tuned", "a", "a_tuned")}},
        },
        "claims": {
            "c2": {"target": "a", "baselines": ["q"]},
            "c2_tuned": {"target": "a_tuned", "baselines": ["q_tuned"]},
        },
    }  # fmt: skip
    colours = palette.experiment_colours(config, "s")
    assert colours["a"] == palette.TARGET and colours["q"] == palette.BASELINE
    assert len(set(colours.values())) == 4  # the tuned ones take free colours


def test_the_schema_names_a_missing_baselines_key(config, schema):
    import jsonschema

    bad = copy.deepcopy(config)
    bad["experiments"]["swing_robustness"]["robustness"].pop("baselines")
    with pytest.raises(jsonschema.ValidationError, match="'baselines' is a required property"):
        jsonschema.validate(bad, schema)
    jsonschema.validate(config, schema)  # the shipped config passes


def test_equivalence_is_two_one_sided_t_tests_at_the_bonferroni_level():
    # known answer: scipy's one-sample t tests of the differences against the bounds
    # +-effect x SD, each one-sided at alpha / tests, agree with the closed form
    from scipy.stats import ttest_1samp

    rng = np.random.default_rng(7)
    for n, tests, shift in [(26, 9, 0.0), (26, 9, 0.2), (26, 9, 0.4), (26, 1, 0.3), (60, 9, 0.3)]:
        for _ in range(20):
            diff = rng.normal(shift, 1.0, n)
            sd = diff.std(ddof=1)
            low = ttest_1samp(diff + 0.8 * sd, 0.0, alternative="greater").pvalue
            high = ttest_1samp(diff - 0.8 * sd, 0.0, alternative="less").pvalue
            expected = max(low, high) < 0.05 / tests
            got = robustness.equivalent(
                np.array([diff.mean()]), np.array([sd]), np.array([n]), np.array([tests]), 0.8
            )
            assert bool(got[0]) == expected, (n, tests, shift)
    # 26 paired trials over 9 readings exclude d = 0.8 only where |d_z| < about 0.26
    sd = np.ones(2)
    n, tests = np.array([26, 26]), np.array([9, 9])
    got = robustness.equivalent(np.array([0.25, 0.28]), sd, n, tests, 0.8)
    assert got.tolist() == [True, False]
    # equal differences: equivalent where all zero; two trials or fewer never decide
    assert robustness.equivalent(
        np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 0.1]), np.array([5, 5, 1]),
        np.array([1, 1, 1]), 0.8,
    ).tolist() == [True, False, False]  # fmt: skip


def test_a_well_powered_null_answers_no_difference_not_inconclusive():
    # problem "d", 26 trials: v differs from the baseline by noise of SD 1 around 0
    # (d_z = 0); problem "e", the same at 6 trials with a shift of 0.3 SD: too few trials
    # to detect it or to exclude d = 0.8 (t_{0.975, 5} / sqrt(6) = 1.05 > 0.8)
    rng = np.random.default_rng(3)
    rows = []
    for problem, n, shift in (("d", 26, 0.0), ("e", 6, 0.3)):
        noise = rng.normal(0.0, 1.0, n)
        noise = (noise - noise.mean()) / noise.std(ddof=1) + shift  # SD 1 exactly
        base = np.linspace(100.0, 150.0, n)
        for condition, values in {"b": base, "v": base + noise}.items():
            for trial in range(n):
                rows.append(
                    {
                        "problem": problem,
                        "condition": condition,
                        "trial": trial,
                        "learning_reward": values[trial],
                        "gain_over_random": 10.0 + trial,
                    }
                )
    robust = robustness.effects(pd.DataFrame(rows), ["v"], ["b"]).set_index("problem")
    assert bool(robust.loc["d", "equivalent"]) and not bool(robust.loc["e", "equivalent"])
    assert (robust["outcome"] == robustness.NEITHER).all()
    counts = robustness.claim_counts(robust.reset_index(), "learns_faster")
    assert (counts["no_effect"], counts["inconclusive"], counts["specifications"]) == (1, 1, 2)
    outcome = counts["table"].set_index("problem")["outcome"]
    assert outcome["d"] == robustness.NO_EFFECT and outcome["e"] == robustness.INCONCLUSIVE
    line = summary.robustness_text(claims.Verdict("x", "", "", robustness=counts))
    assert line.startswith(
        "holds in 0 of 2 specifications, fails in 0, no difference of the declared size in 1, "
        "inconclusive in 1"
    )


def test_claim_3_finds_no_difference_only_where_both_loop_measures_exclude_one():
    specs = {
        ("a", "v1"): {"stagnant_fraction": N, "greedy_stagnant": N, "giant_swing_at_end": N},
        ("a", "v2"): {"stagnant_fraction": N, "greedy_stagnant": N, "giant_swing_at_end": N},
    }
    rows = robust_rows(specs, set(specs))
    loops = rows["metric"] != "giant_swing_at_end"
    one = (rows["variant"] == "v1") | (rows["metric"] == "stagnant_fraction")
    rows["equivalent"] = loops & one
    counts = robustness.claim_counts(rows, "avoids_stagnant_loops")
    outcome = counts["table"].set_index("variant")["outcome"]
    assert outcome["v1"] == robustness.NO_EFFECT and outcome["v2"] == robustness.INCONCLUSIVE
