"""The power calculation that sizes the comparative experiments (lsq.analysis.power), on
problems with known answers: the signed-rank test's exact null, its p against scipy's, both
tests' size at no effect, the normal approximation at large n (which fixes the unpaired
effect's scale), and the shipped sizes against it."""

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
        needed = power.trials_needed(
            declared.get("effect", EFFECT), declared.get("power", POWER), tests=tests
        )
        assert experiment.n_trials >= needed, (name, experiment.n_trials, needed)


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
