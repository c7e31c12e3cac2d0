"""The power calculation that sizes the robustness experiments (lsq.analysis.power), on problems
with known answers: the signed-rank test's exact null, its p against scipy's, its size at
no effect, the normal approximation at large n, and the shipped sizes against it."""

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
