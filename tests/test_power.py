"""The power calculation that sizes the comparative experiments (lsq.analysis.power), on
problems with known answers: the signed-rank test's exact null, its p against scipy's, both
tests' size at no effect, the normal approximation at large n (which fixes the unpaired
effect's scale), the chance of an inconclusive specification at the ends of its band, and
the shipped sizes against it."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats as scipy_stats

from lsq.analysis import power
from lsq.analysis.robustness import EFFECT, POWER
from lsq.run.plan import Plan
from lsq.validation import ConfigError


def test_the_null_distribution_counts_the_subsets_of_ranks():
    # n = 3: the 8 sign patterns give W+ = 0, 1, 2, 3 (twice: {3}, {1, 2}), 3, 4, 5, 6
    assert power.signed_rank_null(3) * 8 == pytest.approx([1, 1, 1, 2, 1, 1, 1])
    pmf = power.signed_rank_null(12)
    assert pmf.sum() == pytest.approx(1.0) and pmf == pytest.approx(pmf[::-1])


@pytest.mark.parametrize("n", [5, 9, 16, 26])
def test_the_exact_p_is_scipys(n):
    rng = np.random.default_rng(n)
    for _ in range(5):
        diff = rng.normal(0.4, 1.0, n)
        ranks = scipy_stats.rankdata(np.abs(diff))
        w_plus = int(ranks[diff > 0].sum())
        expected = scipy_stats.wilcoxon(diff, zero_method="zsplit", method="exact").pvalue
        assert power.signed_rank_p(np.array([w_plus]), n)[0] == pytest.approx(expected)


def test_at_no_effect_the_test_rejects_at_most_its_level():
    # the exact test is conservative (its p takes few values): at most alpha, not far below
    size = power.paired_power(20, 0.0, 0.05, 1)
    assert 0.035 <= size <= 0.05 + 3 * np.sqrt(0.05 * 0.95 / power.SAMPLES)
    assert power.paired_power(20, 0.0, 0.05, 9) <= 0.05 / 9 + 0.002


def test_at_large_n_the_power_is_the_normal_approximations():
    # the signed-rank test's efficiency against the t test is 3 / pi for normal differences:
    # power ~ Phi(d sqrt(n 3 / pi) - z_{alpha/2})
    n, d = 60, 0.4
    approx = scipy_stats.norm.cdf(d * np.sqrt(n * 3 / np.pi) - scipy_stats.norm.ppf(0.975))
    assert power.paired_power(n, d, 0.05, 1) == pytest.approx(approx, abs=0.03)


def test_the_unpaired_test_rejects_at_most_its_level_at_no_effect():
    for tests in (1, 13):
        size = power.unpaired_power(20, 0.0, 0.05, tests)
        assert size <= 0.05 / tests + 3 * np.sqrt(0.05 / tests / power.SAMPLES)
    assert power.unpaired_power(20, 0.0, 0.05, 1) >= 0.035


def test_the_unpaired_effect_is_in_sds_of_a_difference_of_two_trials():
    # Mann-Whitney's efficiency against the two-sample t test is 3 / pi; a difference of
    # two independent unit-SD trials has SD sqrt(2), so a mean shift of d sqrt(2) SDs of
    # one trial: power ~ Phi(d sqrt(2) sqrt(n / 2 x 3 / pi) - z_{alpha/2})
    n, d = 60, 0.3
    approx = scipy_stats.norm.cdf(
        d * np.sqrt(2) * np.sqrt(n / 2 * 3 / np.pi) - scipy_stats.norm.ppf(0.975)
    )
    assert power.unpaired_power(n, d, 0.05, 1) == pytest.approx(approx, abs=0.03)
    # on that scale, independent pairs fed to the paired test need about as many trials
    assert (
        abs(
            power.trials_needed(0.8, 0.8, tests=13, paired=False)
            - power.trials_needed(0.8, 0.8, tests=13)
        )
        <= 3
    )


def test_power_grows_with_the_trials_and_the_effect_and_falls_with_the_tests():
    assert power.paired_power(10, 0.8, 0.05, 9) < power.paired_power(20, 0.8, 0.05, 9)
    assert power.paired_power(20, 0.5, 0.05, 9) < power.paired_power(20, 0.8, 0.05, 9)
    assert power.paired_power(20, 0.8, 0.05, 9) < power.paired_power(20, 0.8, 0.05, 1)
    # 2 trials never reject at 0.05: their smallest two-sided p is 2 / 2^2 = 0.5
    assert power.paired_power(2, 3.0, 0.05, 1) == 0.0


def test_trials_needed_is_the_first_size_that_reaches_the_power():
    n = power.trials_needed(0.8, 0.8, 0.05, 9)
    assert power.paired_power(n, 0.8, 0.05, 9) >= 0.8 > power.paired_power(n - 1, 0.8, 0.05, 9)
    assert n == 26


def test_at_no_effect_an_inconclusive_specification_is_one_the_equivalence_test_misses():
    # true effect 0: sqrt(n) x d_z is Student's t with n - 1 degrees of freedom, so the
    # equivalence test answers with P(|T| < 0.8 sqrt(n) - t_q) and the rank test rejects
    # with at most alpha / tests: inconclusive is the rest
    n, tests = 26, 9
    q = scipy_stats.t.ppf(1 - 0.05 / tests, n - 1)
    answered = 2 * scipy_stats.t.cdf(0.8 * np.sqrt(n) - q, n - 1) - 1
    significant, equivalent = power._paired_outcomes(n, 0.8, 0.05, tests, power.SAMPLES, 0.0)
    assert equivalent.mean() == pytest.approx(answered, abs=3 * np.sqrt(0.25 / power.SAMPLES))
    assert significant.mean() <= 0.05 / tests + 0.002
    assert not (significant & equivalent).any()  # at 26 trials the band's edges lie apart


def test_at_the_declared_effect_an_inconclusive_specification_is_a_miss_of_the_rank_test():
    # true effect = the bound: the equivalence test excludes it at most alpha / tests of
    # the time, so inconclusive is about 1 - power
    n, tests = 26, 9
    significant, equivalent = power._paired_outcomes(n, 0.8, 0.05, tests, power.SAMPLES, 0.8)
    assert equivalent.mean() <= 0.05 / tests + 0.002
    assert significant.mean() == pytest.approx(power.paired_power(n, 0.8, 0.05, tests), abs=0.015)


def test_the_inconclusive_band_closes_as_the_trials_grow():
    chances = [power.inconclusive_chance(n, 0.8, 0.05, 9) for n in (10, 26, 46, 80)]
    assert chances == sorted(chances, reverse=True)
    assert chances[0] > 0.9 and chances[-1] < 0.001
    # its worst lies inside the band, above both of its ends
    ends = [power._paired_outcomes(26, 0.8, 0.05, 9, power.SAMPLES, d) for d in (0.0, 0.8)]
    assert all(chances[1] > np.mean(~sig & ~eq) + 0.1 for sig, eq in ends)
    n = power.trials_to_answer(0.8, 0.1, 0.05, 9)
    assert (
        power.inconclusive_chance(n, 0.8, 0.05, 9)
        <= 0.1
        < power.inconclusive_chance(n - 1, 0.8, 0.05, 9)
    )
    assert n == 46


@pytest.mark.parametrize("at_most", [0.0, 1.0, 1.5])
def test_an_inconclusive_share_out_of_range_is_named(at_most):
    with pytest.raises(ConfigError, match=f"inconclusive={at_most}"):
        power.trials_to_answer(0.8, at_most, tests=9)


def test_the_schema_refuses_an_inconclusive_share_out_of_range(config, schema):
    import copy

    import jsonschema

    bad = copy.deepcopy(config)
    bad["experiments"]["cartpole_robustness"]["robustness"]["power"] = {
        "effect": 0.8,
        "inconclusive": 1.5,
    }
    with pytest.raises(jsonschema.ValidationError, match="1.5 is greater than or equal"):
        jsonschema.validate(bad, schema)


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"effect": 0.8, "power": 1.0}, "power=1.0"),
        ({"effect": float("nan"), "power": 0.8}, "effect=nan"),
        ({"effect": 0.8, "power": 0.8, "tests": 0}, "tests=0"),
        ({"effect": 0.8, "power": 0.8, "alpha": 0.0}, "alpha=0.0"),
    ],
)
def test_bad_input_names_the_argument(kwargs, key):
    with pytest.raises(ConfigError, match=key):
        power.trials_needed(**kwargs)


def test_every_robustness_experiment_is_sized_by_its_power_at_paper_scale(config):
    paper = Plan(config, "paper", validate=False)
    names = paper.robustness_experiments()
    assert {"swing_robustness", "acrobot_v1_robustness", "cartpole_robustness"} <= set(names)
    for name in names:
        experiment = paper.experiments[name]
        declared = experiment.spec["robustness"].get("power", {})
        tests = len(experiment.spec["robustness"]["variants"])
        effect = declared.get("effect", EFFECT)
        needed = power.trials_needed(effect, declared.get("power", POWER), tests=tests)
        if "inconclusive" in declared:
            needed = max(
                needed, power.trials_to_answer(effect, declared["inconclusive"], tests=tests)
            )
        assert experiment.n_trials >= needed, (name, experiment.n_trials, needed)


def test_the_standard_tasks_studies_bound_the_chance_of_an_inconclusive_answer(config):
    # the giant swing's study is the declared exception (its cost: docs/design.md)
    for name in ("acrobot_v1_robustness", "cartpole_robustness"):
        assert config["experiments"][name]["robustness"]["power"]["inconclusive"] == 0.1
    assert "inconclusive" not in config["experiments"]["swing_robustness"]["robustness"]["power"]


def _family(experiment) -> int:
    """The tests of one (problem, metric) of lsq.analysis.stats.tests: each target against
    every condition except the targets before it."""
    conditions, targets = len(experiment.conditions), len(experiment.targets)
    return targets * conditions - targets * (targets + 1) // 2


def test_every_experiment_judging_claims_2_3_5_6_is_sized_by_the_power_rule(config):
    paper = Plan(config, "paper", validate=False)
    judged = {
        name
        for claim in config["claims"].values()
        if claim["judge"] in ("learns_faster", "avoids_stagnant_loops")
        for name in claim["experiments"]
    }
    assert {"swing", "acrobot_v1", "cartpole"} <= judged
    for name in judged:
        experiment = paper.experiments[name]
        paired = paper.analysis_spec(name).paired
        tests = _family(experiment)
        needed = power.trials_needed(EFFECT, POWER, tests=tests, paired=paired)
        assert experiment.n_trials >= needed, (name, experiment.n_trials, needed)
