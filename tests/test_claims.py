"""Each judge turns statistics into a verdict by its stated rule, in both directions."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pytest
import yaml

from lsq.analysis import claims

BANDIT_CLAIM = {
    "judge": "bandit_target_vs_baseline",
    "experiments": ["b"],
    "target": "ls",
    "baseline": "ucb",
}
SWING_CLAIM = {"experiments": ["s"], "target": "ls_q", "baseline": "q"}


def bandit_evidence(outcomes: list[str], arms: int = 2) -> dict[str, claims.Evidence]:
    tests = pd.DataFrame(
        {
            "problem": [f"p{i}" for i in range(len(outcomes))],
            "target": "ls",
            "other": "ucb",
            "diff_mean": -1.0,
            "ci_low": -2.0,
            "ci_high": -0.5,
            "p_holm": 0.01,
            "outcome": outcomes,
        }
    )
    arms_of = {f"p{i}": arms for i in range(len(outcomes))}
    return {"b": claims.Evidence("b", "bandit", tests, pd.DataFrame(), pd.DataFrame(), arms_of)}


@pytest.mark.parametrize(
    ("outcomes", "verdict"),
    [
        (["target better"] * 3, claims.REPLICATES),
        (["target better", "target better", "target worse"], claims.PARTLY),
        (["target worse", "target worse", "target better"], claims.FAILS),
        (["no significant difference"] * 3, claims.PARTLY),
    ],
)
def test_bandit_judge_counts_wins_and_losses(outcomes, verdict):
    assert claims.judge(BANDIT_CLAIM, bandit_evidence(outcomes)).verdict == verdict


def test_bandit_judge_ignores_problems_with_more_arms():
    evidence = bandit_evidence(["target worse"] * 3, arms=10)
    assert claims.judge(BANDIT_CLAIM, evidence).verdict == claims.NOT_RUN


# Gains over the random level (mean, ci_low, ci_high) by condition: both learn.
LEARN = {"ls_q": (30.0, 20.0, 40.0), "q": (40.0, 30.0, 50.0)}


def swing_evidence(
    outcomes: dict[str, str],
    baseline_stagnant_low: float = 0.05,
    greedy_low: float | None = None,
    gains: dict[str, tuple[float, float, float]] | None = LEARN,
):
    tests = pd.DataFrame(
        [
            {
                "problem": "default",
                "metric": metric,
                "target": "ls_q",
                "other": "q",
                "diff_mean": 1.0,
                "ci_low": 0.5,
                "ci_high": 1.5,
                "p_holm": 0.01,
                "outcome": outcome,
            }
            for metric, outcome in outcomes.items()
        ]
    )
    lows = {"stagnant_fraction": baseline_stagnant_low}
    if greedy_low is not None:
        lows["greedy_stagnant"] = greedy_low
    final = pd.DataFrame(
        [
            {
                "problem": "default",
                "condition": "q",
                "metric": metric,
                "mean": 0.2,
                "ci_low": low,
                "ci_high": 0.3,
            }
            for metric, low in lows.items()
        ]
        + [
            {
                "problem": "default",
                "condition": condition,
                "metric": "gain_over_random",
                "mean": mean,
                "ci_low": low,
                "ci_high": high,
            }
            for condition, (mean, low, high) in (gains or {}).items()
        ]  # fmt: skip
    )
    return {"s": claims.Evidence("s", "swing", tests, final, pd.DataFrame())}


NONE = "no significant difference"


@pytest.mark.parametrize(
    ("outcomes", "verdict"),
    [
        (
            {"learning_reward": "target better", "final_reward": NONE, "first_swing_episode": NONE},
            claims.REPLICATES,
        ),
        (
            {
                "learning_reward": "target better",
                "final_reward": "target worse",
                "first_swing_episode": NONE,
            },
            claims.FAILS,
        ),
        (
            {"learning_reward": NONE, "final_reward": NONE, "first_swing_episode": "target better"},
            claims.PARTLY,
        ),
        (
            {
                "learning_reward": "target worse",
                "final_reward": "target worse",
                "first_swing_episode": "target worse",
            },
            claims.FAILS,
        ),
    ],
)
def test_learns_faster_judge(outcomes, verdict):
    claim = {**SWING_CLAIM, "judge": "learns_faster"}
    assert claims.judge(claim, swing_evidence(outcomes)).verdict == verdict


@pytest.mark.parametrize(
    ("stuck", "first", "premise_low", "verdict"),
    [
        ("target better", NONE, 0.05, claims.REPLICATES),
        ("target better", "target worse", 0.05, claims.PARTLY),
        ("target better", NONE, 0.0, claims.FAILS),  # no loops in the baseline: no premise
        (NONE, NONE, 0.05, claims.FAILS),
    ],
)
def test_stagnant_loop_judge_needs_the_premise(stuck, first, premise_low, verdict):
    claim = {**SWING_CLAIM, "judge": "avoids_stagnant_loops"}
    evidence = swing_evidence(
        {"stagnant_fraction": stuck, "first_swing_episode": first}, premise_low
    )
    assert claims.judge(claim, evidence).verdict == verdict


@pytest.mark.parametrize(
    ("stuck", "greedy", "learning_low", "greedy_low", "verdict"),
    [
        # loops only under the greedy policy (exploration hides them from the detector)
        (NONE, "target better", 0.0, 0.1, claims.REPLICATES),
        (NONE, NONE, 0.0, 0.1, claims.FAILS),
        # loops on both measures: fewer on both replicates, on one only is partly
        ("target better", "target better", 0.05, 0.1, claims.REPLICATES),
        ("target better", NONE, 0.05, 0.1, claims.PARTLY),
        (NONE, "target better", 0.05, 0.1, claims.PARTLY),
        # no loops on either measure: no premise, whatever the differences
        ("target better", "target better", 0.0, 0.0, claims.FAILS),
    ],
)
def test_stagnant_loop_judge_reads_both_measures(stuck, greedy, learning_low, greedy_low, verdict):
    claim = {**SWING_CLAIM, "judge": "avoids_stagnant_loops"}
    outcomes = {"stagnant_fraction": stuck, "greedy_stagnant": greedy, "first_swing_episode": NONE}
    result = claims.judge(claim, swing_evidence(outcomes, learning_low, greedy_low))
    assert result.verdict == verdict
    assert "under the greedy policy at the end" in result.summary


def test_stagnant_loop_verdict_shows_how_well_each_policy_does():
    claim = {**SWING_CLAIM, "judge": "avoids_stagnant_loops"}
    evidence = swing_evidence({"stagnant_fraction": "target better", "first_swing_episode": NONE})
    rewards = pd.DataFrame(
        {"problem": "default", "condition": ["ls_q", "q"], "metric": "greedy_reward",
         "mean": [116.0, 203.0], "ci_low": 0.0, "ci_high": 1.0}
    )  # fmt: skip
    evidence["s"].final = pd.concat([evidence["s"].final, rewards], ignore_index=True)
    summary = claims.judge(claim, evidence).summary
    assert "For context (not part of the rule), means: greedy_reward ls_q 116, q 203." in summary


def sweep_evidence(target_means, baseline_means, outcomes, random_level=0.0):
    """One sweep of final-reward means per setting, the target's outcomes against the
    baseline, and both conditions' random-action level (``random_reward``) at every
    setting; a random level of zero makes the relative range (max - min) / max."""
    settings = [f"s{i}" for i in range(len(outcomes))]
    tests = pd.DataFrame(
        {
            "problem": settings,
            "metric": "final_reward",
            "target": "ls_q",
            "other": "q",
            "outcome": outcomes,
        }
    )
    final = pd.DataFrame(
        [
            {"problem": p, "condition": c, "metric": metric, "mean": m}
            for c, values in (("ls_q", target_means), ("q", baseline_means))
            for p, v in zip(settings, values, strict=True)
            for metric, m in (("final_reward", v), ("random_reward", random_level))
        ]
    )
    return {"s": claims.Evidence("s", "swing_sensitivity", tests, final, pd.DataFrame())}


WORSE = "target worse"
BETTER = "target better"


@pytest.mark.parametrize(
    ("target", "baseline", "outcomes", "verdict"),
    [
        ([100, 95, 98], [100, 50, 70], [NONE, BETTER, BETTER], claims.REPLICATES),
        ([100, 50, 98], [100, 95, 98], [NONE, WORSE, NONE], claims.FAILS),
        ([100, 50, 98], [100, 95, 98], [NONE, NONE, NONE], claims.PARTLY),
        # worse at one of three settings (under half) with a narrower range: (b) counts
        ([90, 88, 89], [100, 50, 70], [WORSE, NONE, NONE], claims.PARTLY),
    ],
)
def test_no_tuning_judge(target, baseline, outcomes, verdict):
    claim = {**SWING_CLAIM, "judge": "needs_no_tuning"}
    assert claims.judge(claim, sweep_evidence(target, baseline, outcomes)).verdict == verdict


@pytest.mark.parametrize(
    ("means", "level", "expected"),
    [
        ([100.0, 50.0, 75.0], 0.0, 0.5),  # zero random level: (max - min) / max
        ([100.0, 50.0, 75.0], 20.0, 50 / 80),
        # Acrobot-v1's -1 per step: every mean negative, the random level -500
        ([-100.0, -300.0, -200.0], -500.0, 200 / 400),
        ([-100.0, -100.0], -500.0, 0.0),
        # the best setting does not beat random: undefined
        ([-520.0, -600.0], -500.0, float("nan")),
        ([-500.0, -600.0], -500.0, float("nan")),
        ([10.0, 5.0], float("nan"), float("nan")),
    ],
)
def test_relative_range_is_measured_from_the_random_level(means, level, expected):
    value = claims.relative_range(pd.Series(means), level)
    assert value == pytest.approx(expected, nan_ok=True)


def test_relative_range_ignores_a_shift_and_a_scale_of_the_reward():
    means = pd.Series([3.0, -1.0, 2.0])
    base = claims.relative_range(means, -4.0)
    assert claims.relative_range(means * 7 - 1000, -4.0 * 7 - 1000) == pytest.approx(base)


def test_negative_rewards_get_a_range_and_can_replicate():
    # Acrobot-v1-like: ls_q loses 50 of its 400 over random, q 200 of its 400
    evidence = sweep_evidence([-100, -150, -120], [-100, -300, -200], [NONE] * 3, -500.0)
    verdict = claims.judge({**SWING_CLAIM, "judge": "needs_no_tuning"}, evidence)
    assert verdict.verdict == claims.REPLICATES
    assert "relative range of final reward (from the random level) ls_q 0.12; q 0.50" in (
        verdict.summary
    )


def test_a_range_whose_best_setting_does_not_beat_random_gives_no_credit():
    # q is worse than random everywhere: its range is undefined, so (b) cannot hold even
    # though ls_q's own range is narrow; ls_q is worse at two of three settings
    evidence = sweep_evidence([-400, -420, -410], [-550, -600, -560], [WORSE, WORSE, NONE], -500)
    verdict = claims.judge({**SWING_CLAIM, "judge": "needs_no_tuning"}, evidence)
    assert verdict.verdict == claims.FAILS
    expected = "q undefined (its best setting's final reward -550 does not beat its random level"
    assert f"{expected} -500)" in verdict.summary
    assert "so (b) gives no credit" in verdict.summary


def gated_evidence(worse: int, settings: int) -> dict[str, claims.Evidence]:
    """A sweep where ls_q is narrower than q (so (b) holds) and significantly worse at
    ``worse`` of ``settings`` settings."""
    target = [90.0 - i for i in range(settings)]
    baseline = [100.0 - 10 * i for i in range(settings)]
    outcomes = [WORSE] * worse + [NONE] * (settings - worse)
    return sweep_evidence(target, baseline, outcomes)


@pytest.mark.parametrize(
    ("worse", "settings", "verdict"),
    [
        (0, 4, claims.REPLICATES),  # (a) and (b)
        (1, 4, claims.PARTLY),  # worse at a quarter: (b) counts
        (2, 4, claims.FAILS),  # worse at exactly half: the gate is closed
        (4, 9, claims.PARTLY),  # 4 of 9: fewer than half
        (5, 9, claims.FAILS),
        (1, 2, claims.FAILS),  # the smoke sweeps' two settings: one is half
    ],
)
def test_the_gate_opens_below_half_of_the_settings(worse, settings, verdict):
    claim = {**SWING_CLAIM, "judge": "needs_no_tuning"}
    assert claims.judge(claim, gated_evidence(worse, settings)).verdict == verdict


def test_the_gate_says_when_it_removes_credit_and_why():
    claim = {**SWING_CLAIM, "judge": "needs_no_tuning"}
    closed = claims.judge(claim, gated_evidence(5, 9)).summary
    assert "The gate removes the credit of (b): ls_q is significantly worse than q at 5 of 9 " in (
        closed
    )
    assert "settings of s (at least half)" in closed
    assert "gate" not in claims.judge(claim, gated_evidence(4, 9)).summary


def test_the_gate_holds_in_every_sweep():
    # the first sweep is fine; the second has ls_q worse at 2 of 3: the gate is closed
    claim = {**SWING_CLAIM, "experiments": ["s", "t"], "judge": "needs_no_tuning"}
    evidence = {
        **gated_evidence(1, 3),
        "t": claims.Evidence("t", "swing_sensitivity", *[
            gated_evidence(2, 3)["s"].tests, gated_evidence(2, 3)["s"].final, pd.DataFrame()
        ]),
    }  # fmt: skip
    verdict = claims.judge(claim, evidence)
    assert verdict.verdict == claims.FAILS
    assert "at 2 of 3 settings of t (at least half)" in verdict.summary
    assert "settings of s" not in verdict.summary.split("The gate")[1]


def test_unknown_judge_is_an_error():
    with pytest.raises(ValueError, match="no_such_judge"):
        claims.judge({"judge": "no_such_judge"}, {})


def test_a_claim_against_several_baselines_is_judged_against_each():
    claim = {**SWING_CLAIM, "judge": "avoids_stagnant_loops", "baselines": ["q", "q2"]}
    evidence = swing_evidence({"stagnant_fraction": "target better", "first_swing_episode": NONE})
    second = evidence["s"].tests.assign(other="q2")
    final = evidence["s"].final
    evidence["s"].tests = pd.concat([evidence["s"].tests, second], ignore_index=True)
    # q shows loops (CI above 0), q2 none: replicates against q, not against q2 -> partly
    evidence["s"].final = pd.concat(
        [final, final.assign(condition="q2", ci_low=0.0)], ignore_index=True
    )
    verdict = claims.judge(claim, evidence)
    assert verdict.verdict == claims.PARTLY
    assert "Against q: replicates" in verdict.summary
    assert "Against q2: does not replicate" in verdict.summary


def test_levelling_says_which_curves_were_still_rising():
    from lsq.analysis.claims import levelling

    final = pd.DataFrame(
        {
            "problem": ["default"] * 4,
            "condition": ["a", "b", "c", "zz"],
            "metric": ["late_slope"] * 3 + ["final_reward"],
            "mean": [0.4, 0.01, -0.5, 9.0],
            "ci_low": [0.2, -0.1, -0.9, 8.0],
            "ci_high": [0.6, 0.1, -0.1, 10.0],
        }
    )
    text = levelling(final)
    assert "a still rising, +0.40 [0.20, 0.60]" in text  # to the CI's precision
    assert "b level (CI includes 0)" in text
    assert "c still falling" in text
    assert "zz" not in text  # not a slope
    assert levelling(final, ["b"]).count("per episode") == 1
    assert levelling(final[final["metric"] != "late_slope"]) == ""


# ---- a non-learner cannot win a claim (issue 11, part 5) --------------------------------

LEARNS_FASTER = {**SWING_CLAIM, "judge": "learns_faster"}
AVOIDS_LOOPS = {**SWING_CLAIM, "judge": "avoids_stagnant_loops"}
# Outcomes under which each judge alone would say "replicates".
WINNING = {
    "learns_faster": {
        "learning_reward": "target better", "final_reward": NONE, "first_swing_episode": NONE,
    },
    "avoids_stagnant_loops": {"stagnant_fraction": "target better",
                                    "first_swing_episode": NONE},
}  # fmt: skip


@pytest.mark.parametrize("claim", [LEARNS_FASTER, AVOIDS_LOOPS], ids=lambda c: c["judge"])
def test_a_target_that_does_not_learn_is_not_testable(claim):
    # The measurement: LS-Q's learning reward 161 against a random level of 162.5,
    # a gain of -1.4 with a CI across zero.  The judge alone would say "replicates".
    gains = {"ls_q": (-1.4, -2.9, 0.1), "q": (40.0, 30.0, 50.0)}
    winning = WINNING[claim["judge"]]
    assert claims.judge(claim, swing_evidence(winning)).verdict == claims.REPLICATES
    verdict = claims.judge(claim, swing_evidence(winning, gains=gains))
    assert verdict.verdict == claims.NOT_TESTABLE
    assert verdict.verdict == "not testable: the target does not learn"
    assert "not significantly above the random-action level" in verdict.summary
    # Every condition's gain is shown beside the verdict.
    assert "ls_q −1.4 [−2.9, 0.1] (not shown to learn)" in verdict.summary  # true minus
    assert "q +40 [30, 50] (learns)" in verdict.summary
    assert verdict.learning in verdict.summary
    assert "Gate: judged only for a target that learns" in verdict.rule


@pytest.mark.parametrize("claim", [LEARNS_FASTER, AVOIDS_LOOPS], ids=lambda c: c["judge"])
def test_a_gain_whose_ci_touches_zero_is_not_learning(claim):
    gains = {"ls_q": (5.0, 0.0, 10.0)}  # ci_low = 0 is not above zero
    verdict = claims.judge(claim, swing_evidence(WINNING[claim["judge"]], gains=gains))
    assert verdict.verdict == claims.NOT_TESTABLE


@pytest.mark.parametrize("claim", [LEARNS_FASTER, AVOIDS_LOOPS], ids=lambda c: c["judge"])
def test_an_unmeasured_gain_is_not_testable(claim):
    verdict = claims.judge(claim, swing_evidence(WINNING[claim["judge"]], gains=None))
    assert verdict.verdict == claims.NOT_TESTABLE
    assert "was not measured" in verdict.summary


@pytest.mark.parametrize("claim", [LEARNS_FASTER, AVOIDS_LOOPS], ids=lambda c: c["judge"])
def test_a_learning_target_is_judged_and_its_gain_shown(claim):
    verdict = claims.judge(claim, swing_evidence(WINNING[claim["judge"]]))
    assert verdict.verdict == claims.REPLICATES
    assert verdict.summary.endswith(
        "Gain over the random level (mean reward per learning episode minus the same "
        "trials' random first episode, mean and 95% CI over trials): "
        "ls_q +30 [20, 40] (learns); q +40 [30, 50] (learns)."
    )


def test_the_gate_is_applied_once_against_several_baselines():
    claim = {**AVOIDS_LOOPS, "baselines": ["q", "q2"]}
    evidence = swing_evidence(WINNING["avoids_stagnant_loops"],
                              gains={"ls_q": (-1.0, -3.0, 1.0)})  # fmt: skip
    second = evidence["s"].tests.assign(other="q2")
    evidence["s"].tests = pd.concat([evidence["s"].tests, second], ignore_index=True)
    verdict = claims.judge(claim, evidence)
    assert verdict.verdict == claims.NOT_TESTABLE  # not "partly", not per baseline
    assert "Against q" not in verdict.summary


@pytest.mark.parametrize(
    ("end", "outcome", "verdict"),
    [
        ("final_reward", NONE, claims.REPLICATES),
        ("final_reward", "target worse", claims.FAILS),
        ("giant_swing_at_end", "target worse", claims.FAILS),
        ("success_at_end", "target worse", claims.FAILS),
        ("final_reward", "target better", claims.REPLICATES),
    ],
)
def test_avoiding_loops_by_ending_worse_does_not_replicate(end, outcome, verdict):
    # Fewer loops than the baseline, but a significantly lower final reward, fewer
    # sustained giant swings or a lower success rate at the end: no credit (the end gate).
    outcomes = {**WINNING["avoids_stagnant_loops"], end: outcome}
    result = claims.judge(AVOIDS_LOOPS, swing_evidence(outcomes))
    assert result.verdict == verdict
    worse = outcome == "target worse"
    assert ("ls_q ends worse than q" in result.summary) == worse
    if worse:
        assert f"ends worse than q ({end}: ls_q − q" in result.summary
        assert "avoiding loops by doing worse is not what the paper claims" in result.summary
        assert result.summary.count("does not replicate") == 1


def test_ending_worse_than_one_baseline_takes_the_credit_against_every_one():
    # The case: against q2 the target swings sooner (partly alone), against q it
    # ends significantly worse; the credit against q2 is gone too, so the claim fails
    # (it read "partly replicates", the mix of the two).
    claim = {**AVOIDS_LOOPS, "baselines": ["q", "q2"]}
    evidence = swing_evidence({"stagnant_fraction": NONE, "first_swing_episode": NONE,
                               "final_reward": "target worse"})  # fmt: skip
    second = swing_evidence({"stagnant_fraction": NONE, "first_swing_episode": "target better",
                             "final_reward": NONE})["s"].tests.assign(other="q2")  # fmt: skip
    evidence["s"].tests = pd.concat([evidence["s"].tests, second], ignore_index=True)
    final = evidence["s"].final
    evidence["s"].final = pd.concat(
        [final, final[final["condition"] == "q"].assign(condition="q2")], ignore_index=True
    )
    alone = claims.judge({**AVOIDS_LOOPS, "baseline": "q2"}, evidence)
    assert alone.verdict == claims.PARTLY  # q2 alone: it swings sooner
    verdict = claims.judge(claim, evidence)
    assert verdict.verdict == claims.FAILS
    assert "Against q2: does not replicate." in verdict.summary
    assert "ends worse than q (final_reward: ls_q − q" in verdict.summary


def test_a_failing_loop_verdict_stays_failing_when_the_target_ends_worse():
    outcomes = {"stagnant_fraction": NONE, "first_swing_episode": NONE,
                "final_reward": "target worse"}  # fmt: skip
    result = claims.judge(AVOIDS_LOOPS, swing_evidence(outcomes))
    assert result.verdict == claims.FAILS
    assert "ends worse than q" in result.summary


def test_the_gain_over_random_summary_by_hand():
    """The gate's input (lsq.analysis.stats): per trial, learning episodes' mean reward minus the
    random episodes' mean reward."""
    from lsq.analysis import stats

    rows = pd.DataFrame(
        {
            "trial": [0, 0, 0, 1, 1, 1, 2, 2, 2],
            "episode": [0, 1, 2] * 3,
            "random": [True, False, False] * 3,
            "reward": [160.0, 170.0, 180.0, 150.0, 150.0, 140.0, 100.0, 90.0, 130.0],
        }
    )
    # trial 0: (170 + 180) / 2 - 160 = 15; trial 1: 145 - 150 = -5; trial 2: 110 - 100 = 10
    assert stats.random_mean("reward")(rows).tolist() == [160.0, 150.0, 100.0]
    assert stats.gain_over_random("reward")(rows).tolist() == [15.0, -5.0, 10.0]
    # No random episode: NaN, so the gate reads "not measured".
    assert stats.gain_over_random("reward")(rows.assign(random=False)).isna().all()


# --- claim families, the standardised effects -------------------------------------------


def family_claims(**member):
    head = {"judge": "learns_faster", "task": "giant swing", "statement": "s"}
    return {
        "faster": head,
        "faster_cartpole": {**head, "family": "faster", "task": "cartpole", **member},
        "other": {"judge": "needs_no_tuning", "statement": "t"},
    }


def test_a_family_is_its_head_and_the_claims_that_name_it():
    found = claims.families(family_claims())
    assert found == {"faster": ["faster", "faster_cartpole"], "other": ["other"]}
    claims.check_families(family_claims())


@pytest.mark.parametrize(
    ("member", "message"),
    [
        ({"family": "nowhere"}, "claims.faster_cartpole.family='nowhere' is not another claim"),
        ({"family": "faster_cartpole"}, "claims.faster_cartpole.family='faster_cartpole' is not"),
        (
            {"judge": "avoids_stagnant_loops"},
            "claims.faster_cartpole.family='faster': its judge",
        ),
        ({"task": "giant swing"}, "claims.faster_cartpole.task='giant swing' is also 'faster'"),
        ({"task": ""}, "claims.faster_cartpole.task is missing"),
    ],
)
def test_a_bad_family_is_refused_naming_the_key(member, message):
    from lsq.validation import ConfigError

    with pytest.raises(ConfigError, match=re.escape(message)):
        claims.check_families(family_claims(**member))


def test_a_family_naming_a_member_is_refused():
    from lsq.validation import ConfigError

    config = family_claims()
    config["third"] = {**config["faster"], "family": "faster_cartpole", "task": "acrobot"}
    with pytest.raises(ConfigError, match=r"claims\.third\.family='faster_cartpole' is itself"):
        claims.check_families(config)


def test_the_plan_refuses_a_bad_family():
    from lsq.run.plan import Plan
    from lsq.validation import ConfigError

    config = yaml.safe_load((Path(__file__).parent.parent / "config" / "config.yaml").read_text())
    Plan(config, "smoke", validate=False).check_claims()  # the project's families pass
    config["claims"]["stray"] = {**next(iter(config["claims"].values())), "family": "none"}
    with pytest.raises(ConfigError, match=r"claims\.stray\.family='none'"):
        Plan(config, "smoke", validate=False).check_claims()


def test_the_scale_is_the_baseline_sd_or_pooled_where_it_has_none():
    # baseline 1, 3, 5: SD 2 (ddof 1); target 2, 4, 6, 8: SD sqrt(20/3)
    trials = pd.DataFrame(
        {
            "problem": "p",
            "condition": ["q"] * 3 + ["ls_q"] * 4 + ["flat"] * 3,
            "learning_reward": [1.0, 3.0, 5.0, 2.0, 4.0, 6.0, 8.0, 7.0, 7.0, 7.0],
        }
    )
    assert claims.effect_scale(trials, "p", "learning_reward", "ls_q", "q") == (
        pytest.approx(2.0),
        claims.BASELINE_SD,
    )
    # a baseline whose trials are all equal: pooled variance (20 + 0) / (4 + 3 - 2) = 4
    sd, which = claims.effect_scale(trials, "p", "learning_reward", "ls_q", "flat")
    assert (sd, which) == (pytest.approx(2.0), claims.POOLED_SD)
    flat_twice = trials.assign(condition=trials["condition"].replace({"q": "flat"}))
    flat_twice = flat_twice[flat_twice["condition"] == "flat"].iloc[:4]
    flat_twice["learning_reward"] = 7.0
    assert claims.effect_scale(flat_twice, "p", "learning_reward", "flat", "flat")[1] == (
        claims.NO_SD
    )
    # a gate row (the target against the random level): the SD of the target's gains
    gains = trials.assign(gain_over_random=trials["learning_reward"])
    sd, which = claims.effect_scale(gains, "p", "gain_over_random", "ls_q", claims.RANDOM_LEVEL)
    assert (sd, which) == (pytest.approx((20 / 3) ** 0.5), claims.GAIN_SD)


def test_standardised_effects_divide_the_effect_and_its_ci_by_the_scale():
    trials = pd.DataFrame(
        {
            "problem": "p",
            "condition": ["q"] * 3 + ["ls_q"] * 3,
            "learning_reward": [1.0, 3.0, 5.0, 4.0, 6.0, 8.0],
            "trial": [0, 1, 2, 0, 1, 2],
        }
    )
    evidence = {
        "s": claims.Evidence(
            "s", "swing", pd.DataFrame(), pd.DataFrame(), pd.DataFrame(), trials=trials
        )  # fmt: skip
    }
    effects = pd.DataFrame(
        [
            {
                "experiment": "s",
                "problem": "p",
                "metric": "learning_reward",
                "target": "ls_q",
                "other": "q",
                "diff_mean": 3.0,
                "ci_low": 1.0,
                "ci_high": 5.0,
            }
        ]  # fmt: skip
    )
    row = claims.standardised(effects, evidence).iloc[0]
    assert (row["std_diff"], row["std_low"], row["std_high"]) == (1.5, 0.5, 2.5)
    assert row["scale"] == claims.BASELINE_SD


def test_a_spread_of_rounding_size_is_no_scale():
    # the acrobot's reward from hanging still: about 1e-13 per trial, printed "0 [0, 0]"
    trials = pd.DataFrame(
        {"problem": "p", "condition": "ls_q", "gain_over_random": [1.2e-14, -3.7e-14, -7.6e-14]}
    )
    assert claims.effect_scale(trials, "p", "gain_over_random", "ls_q", claims.RANDOM_LEVEL)[1] == (
        claims.NO_SD
    )
    assert claims.effect_scale(trials, "p", "gain_over_random", "ls_q", "ls_q")[1] == (claims.NO_SD)


def _final(condition: str, rows: dict[str, tuple[float, float, float]]) -> pd.DataFrame:
    return pd.DataFrame(
        [
            {"condition": condition, "metric": m, "mean": a, "ci_low": b, "ci_high": c, "n": 20}
            for m, (a, b, c) in rows.items()
        ]
    )


def test_learnability_needs_a_gain_above_zero_and_the_success_rate():
    rows = {
        "gain_over_random": (190.0, 180.0, 200.0),
        "random_reward": (-500.0, -500.0, -500.0),
        "learning_reward": (-310.0, -320.0, -300.0),
        "success_last_10": (0.85, 0.79, 0.91),
    }
    spec = {"agent": "q", "success_last_10": 0.8}
    judged = claims.learnability(spec, _final("q", rows))
    assert judged["passed"] and judged["trials"] == 20
    assert "gain over random 190 [180, 200] (CI above zero)" in judged["text"]
    low = {**rows, "success_last_10": (0.7, 0.6, 0.8)}
    assert not claims.learnability(spec, _final("q", low))["passed"]
    flat = {**rows, "gain_over_random": (1.0, -1.0, 3.0)}
    assert not claims.learnability({"agent": "q"}, _final("q", flat))["passed"]
    assert claims.learnability({"agent": "other"}, _final("q", rows))["passed"] is None
    assert claims.learnability(None, _final("q", rows)) is None


def test_learnability_prints_a_signal_of_1e_13_as_such():
    rows = {
        "gain_over_random": (2e-13, -1e-13, 5e-13),
        "random_reward": (1e-13, 0.0, 3e-13),
        "learning_reward": (3e-13, 1e-13, 6e-13),
    }
    judged = claims.learnability({"agent": "q"}, _final("q", rows))
    assert not judged["passed"]
    assert "gain over random 2e-13 [-1e-13, 5e-13]" in judged["text"]


def with_baseline_gains(evidence: dict, learns: list[bool]) -> dict:
    """``evidence``'s sweep with the baseline's gain over random at each setting: a CI
    above zero where ``learns``, reaching zero elsewhere."""
    sweep = evidence["s"]
    settings = list(sweep.tests["problem"])
    gains = pd.DataFrame(
        [
            {"problem": p, "condition": "q", "metric": "gain_over_random", "mean": 5.0,
             "ci_low": 1.0 if ok else -1.0, "ci_high": 9.0}
            for p, ok in zip(settings, learns, strict=True)
        ]
    )  # fmt: skip
    final = pd.concat([sweep.final, gains], ignore_index=True)
    return {"s": claims.Evidence("s", sweep.analysis, sweep.tests, final, pd.DataFrame())}


def test_a_sweep_whose_baseline_does_not_learn_decides_nothing():
    # the same sweep replicates where Q-learning learns at most settings...
    evidence = sweep_evidence([100, 95, 98], [100, 50, 70], [NONE, BETTER, BETTER])
    claim = {**SWING_CLAIM, "judge": "needs_no_tuning"}
    learnt = claims.judge(claim, with_baseline_gains(evidence, [True, True, False]))
    assert learnt.verdict == claims.REPLICATES
    assert "q learns (gain over random, 95% CI above zero) at 2 of 3 settings." in learnt.summary
    # ...and is not testable where it learns at one of three: nothing to tune there
    still = claims.judge(claim, with_baseline_gains(evidence, [True, False, False]))
    assert still.verdict == claims.NO_BASELINE_LEARNING
    assert "at 1 of 3 settings, too few: this sweep is not counted" in still.summary
