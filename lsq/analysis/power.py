"""How many trials a comparative experiment needs: the power of its rank test.

A specification of a robustness experiment (lsq.analysis.robustness) is decided by a two-sided
Wilcoxon signed-rank test of its paired per-trial differences, Holm-corrected over the
``tests`` readings compared on the same domain variant and metric.  A main experiment's
comparison (lsq.analysis.stats.tests) is a two-sided Mann-Whitney U test of two
conditions' trials, Holm-corrected over the ``tests`` comparisons of its (problem,
metric).  Holm's smallest threshold is ``alpha / tests`` and every later one is larger,
so the power of a test at the Bonferroni level ``alpha / tests`` is a lower bound on its
power under Holm whatever the other tests do.

The effect is on one scale for both designs: the mean difference over the SD of the
difference between one trial of each side (normal trials of equal SD).  Paired, that is
the SD of the paired differences (:func:`paired_power`, simulated with the signed-rank
test's exact null distribution, the one ``scipy.stats.wilcoxon`` uses for these sizes:
no ties, no zeros); unpaired, the SD of a difference of two independent trials, sqrt(2)
times one condition's (:func:`unpaired_power`, simulated with ``scipy.stats.mannwhitneyu``
as lsq.analysis.stats calls it).  :func:`trials_needed` gives the smallest number of
trials (per condition) that reaches a target power.  docs/design.md ("Robustness of the
verdicts", "How many trials") gives the sizes this chose.

    python -m lsq.analysis.power --effect 0.8 --power 0.8 --tests 9
    python -m lsq.analysis.power --effect 0.8 --power 0.8 --tests 13 --unpaired
"""

from __future__ import annotations

import argparse
from functools import cache

import numpy as np

from lsq.validation import ConfigError

ALPHA = 0.05
SAMPLES = 20_000  # simulated experiments per power: a standard error below 0.003
SEED = 20130299  # the simulation's own seed (no experiment uses it)
MAX_TRIALS = 200


@cache
def signed_rank_null(n: int) -> np.ndarray:
    """Return P(W+ = w) for w = 0 .. n(n+1)/2 under the null (every sign equally likely)."""
    counts = np.zeros(n * (n + 1) // 2 + 1)
    counts[0] = 1.0
    for rank in range(1, n + 1):
        shifted = counts.copy()
        shifted[rank:] += counts[:-rank]
        counts = shifted
    return counts / counts.sum()


def signed_rank_p(w_plus: np.ndarray, n: int) -> np.ndarray:
    """Return the exact two-sided p of the signed-rank statistics ``w_plus`` of n pairs."""
    pmf = signed_rank_null(n)
    below, above = np.cumsum(pmf), np.cumsum(pmf[::-1])[::-1]  # P(W <= w), P(W >= w)
    w = np.asarray(w_plus, dtype=int)
    return np.minimum(1.0, 2.0 * np.minimum(below[w], above[w]))


def _check(effect: float, alpha: float, tests: int) -> None:
    if not np.isfinite(effect):
        raise ConfigError(f"power: effect={effect!r} must be a finite number")
    if not 0 < alpha < 1:
        raise ConfigError(f"power: alpha={alpha!r} must lie in (0, 1)")
    if isinstance(tests, bool) or not isinstance(tests, int) or tests < 1:
        raise ConfigError(f"power: tests={tests!r} must be a whole number >= 1")


@cache
def paired_power(
    n: int, effect: float, alpha: float = ALPHA, tests: int = 1, samples: int = SAMPLES
) -> float:
    """Return the probability that the two-sided signed-rank test of ``n`` paired trials
    rejects at ``alpha / tests`` when the differences are normal with mean ``effect`` SDs."""
    _check(effect, alpha, tests)
    if n < 1:
        return 0.0
    rng = np.random.default_rng([SEED, n])
    diff = rng.normal(effect, 1.0, size=(samples, n))
    ranks = np.argsort(np.argsort(np.abs(diff), axis=1), axis=1) + 1  # no ties (continuous)
    w_plus = np.where(diff > 0, ranks, 0).sum(axis=1)
    return float(np.mean(signed_rank_p(w_plus, n) < alpha / tests))


@cache
def unpaired_power(
    n: int, effect: float, alpha: float = ALPHA, tests: int = 1, samples: int = SAMPLES
) -> float:
    """Return the probability that the two-sided Mann-Whitney U test of ``n`` trials per
    condition rejects at ``alpha / tests`` when the trials are normal with equal SD and
    their means differ by ``effect`` SDs of a difference of two trials (``effect *
    sqrt(2)`` SDs of one trial)."""
    _check(effect, alpha, tests)
    if n < 2:
        return 0.0
    from scipy import stats as scipy_stats  # 1.3 s to import: only where it is needed

    rng = np.random.default_rng([SEED, n, 2])
    other = rng.normal(0.0, 1.0, size=(samples, n))
    target = rng.normal(effect * np.sqrt(2.0), 1.0, size=(samples, n))
    p = scipy_stats.mannwhitneyu(target, other, alternative="two-sided", axis=1).pvalue
    return float(np.mean(p < alpha / tests))


def power_of(paired: bool):
    """Return the power function of the design: :func:`paired_power` or :func:`unpaired_power`."""
    return paired_power if paired else unpaired_power


def trials_needed(
    effect: float,
    power: float,
    alpha: float = ALPHA,
    tests: int = 1,
    *,
    paired: bool = True,
    most: int = MAX_TRIALS,
) -> int:
    """Return the smallest number of trials (per condition) whose :func:`paired_power`, or
    :func:`unpaired_power` if not ``paired``, reaches ``power``; ConfigError if none up to
    ``most`` does."""
    _check(effect, alpha, tests)
    if not 0 < power < 1:
        raise ConfigError(f"power: power={power!r} must lie in (0, 1)")
    power_at = power_of(paired)
    for n in range(2, most + 1):
        if power_at(n, effect, alpha, tests) >= power:
            return n
    raise ConfigError(
        f"power: no size up to {most} trials detects effect={effect} with power {power} "
        f"at alpha={alpha} over {tests} tests"
    )


def main(argv: list[str] | None = None) -> None:
    """Command line: the trials needed, and the power at a few sizes around it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--effect", type=float, required=True, help="standardised paired effect")
    parser.add_argument("--power", type=float, default=0.8)
    parser.add_argument("--alpha", type=float, default=ALPHA)
    parser.add_argument("--tests", type=int, default=1, help="tests in the Holm family")
    parser.add_argument(
        "--unpaired", action="store_true", help="Mann-Whitney U of two conditions' trials"
    )
    args = parser.parse_args(argv)
    paired = not args.unpaired
    power_at = power_of(paired)
    n = trials_needed(args.effect, args.power, args.alpha, args.tests, paired=paired)
    kind = "paired trials" if paired else "trials per condition"
    print(f"{n} {kind}: power {power_at(n, args.effect, args.alpha, args.tests):.3f}")
    for size in sorted({max(2, n - 4), max(2, n - 2), n + 2, 10, 20, 30, 50}):
        print(f"  {size:3d} trials: {power_at(size, args.effect, args.alpha, args.tests):.3f}")


if __name__ == "__main__":
    main()
