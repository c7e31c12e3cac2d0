"""How many trials a comparative experiment needs: the power of its rank test, and the
chance that a paired specification ends unanswered.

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
trials (per condition) that reaches a target power.

A paired specification that the test does not decide is still answered where the two
one-sided tests of :func:`equivalent` exclude a difference of ``effect`` either way.
Between what a size can exclude and what it can detect lies a band of effects that ends
*inconclusive*; :func:`inconclusive_chance` is the largest chance of that over the true
effects from 0 to ``effect``, and :func:`trials_to_answer` the smallest size at which it
is at most a declared share (a robustness block's ``power.inconclusive``).
docs/design.md ("Robustness of the verdicts", "How many trials") gives the sizes this
chose.

    python -m lsq.analysis.power --effect 0.8 --power 0.8 --tests 9
    python -m lsq.analysis.power --effect 0.8 --tests 9 --inconclusive 0.1
    python -m lsq.analysis.power --effect 0.8 --power 0.8 --tests 13 --unpaired
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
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


def _check_share(name: str, value: float) -> None:
    """Refuse a probability the sizes are asked for (``power``, ``inconclusive``) outside
    (0, 1), naming it."""
    if not 0 < value < 1:
        raise ConfigError(f"power: {name}={value!r} must lie in (0, 1)")


def _smallest_size(enough: Callable[[int], bool], most: int, failure: str) -> int:
    """Return the smallest number of trials from 2 to ``most`` that is ``enough``;
    ConfigError "power: no size up to <most> trials <failure>" if none is."""
    for n in range(2, most + 1):
        if enough(n):
            return n
    raise ConfigError(f"power: no size up to {most} trials {failure}")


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
    return float(
        np.mean(_signed_rank_rejects(rng.normal(effect, 1.0, size=(samples, n)), alpha / tests))
    )


def _signed_rank_rejects(diff: np.ndarray, level: float) -> np.ndarray:
    """Return whether the exact two-sided signed-rank test of each row of paired
    differences ``diff`` (continuous: no ties, no zeros) rejects at ``level``."""
    n = diff.shape[1]
    ranks = np.argsort(np.argsort(np.abs(diff), axis=1), axis=1) + 1
    w_plus = np.where(diff > 0, ranks, 0).sum(axis=1)
    return signed_rank_p(w_plus, n) < level


def equivalent(
    diff_mean: np.ndarray,
    diff_sd: np.ndarray,
    n: np.ndarray,
    tests: np.ndarray,
    effect: float,
    alpha: float = ALPHA,
) -> np.ndarray:
    """Return whether each paired comparison excludes a standardised difference of
    ``effect`` either way: two one-sided t tests (Lakens 2017) of the bounds
    +-``effect`` x the SD of the differences, each at the Bonferroni level
    ``alpha / tests`` of its family, i.e. the one-sided ``1 - alpha / tests`` t interval
    of the mean difference lies strictly inside the bounds: |d_z| + t / sqrt(n) < effect,
    with d_z the mean difference over its SD.  Differences that are all equal (SD 0) are
    equivalent where they are all zero.  Fewer than 2 trials: never."""
    from scipy.stats import t as student_t  # scipy imported where a test runs

    mean, sd = np.asarray(diff_mean, dtype=float), np.asarray(diff_sd, dtype=float)
    n, tests = np.asarray(n, dtype=int), np.asarray(tests, dtype=int)
    enough = n >= 2
    quantile = student_t.ppf(1.0 - alpha / np.maximum(tests, 1), np.maximum(n - 1, 1))
    with np.errstate(divide="ignore", invalid="ignore"):
        dz = np.abs(mean) / sd
        inside = dz + quantile / np.sqrt(np.maximum(n, 1)) < effect
    return enough & np.where(sd > 0, inside, mean == 0)


# The true effects, as shares of the declared one, over which inconclusive_chance takes its
# largest value: the band between exclusion and detection lies inside [0, effect].
BAND = np.linspace(0.0, 1.0, 17)


def _paired_outcomes(n: int, effect: float, alpha: float, tests: int, samples: int, true: float):
    """Simulate ``samples`` specifications of ``n`` normal paired differences of mean
    ``true`` SDs: whether the signed-rank test rejects at ``alpha / tests``, and whether
    :func:`equivalent` excludes ``effect``."""
    rng = np.random.default_rng([SEED, n, 3, round(true * 1e6)])
    diff = rng.normal(true, 1.0, size=(samples, n))
    significant = _signed_rank_rejects(diff, alpha / tests)
    answered = equivalent(diff.mean(axis=1), diff.std(axis=1, ddof=1), n, tests, effect, alpha)
    return significant, answered


@cache
def inconclusive_chance(
    n: int,
    effect: float,
    alpha: float = ALPHA,
    tests: int = 1,
    samples: int = SAMPLES,
    above: float = 1.0,
) -> float:
    """Return the largest chance, over true standardised paired effects from 0 to
    ``effect`` (``BAND``), that a specification of ``n`` paired trials is neither decided
    by the signed-rank test at ``alpha / tests`` nor excludes ``effect`` by
    :func:`equivalent`.  The search stops at the first true effect whose chance exceeds
    ``above`` and returns that chance (enough to refuse a size)."""
    _check(effect, alpha, tests)
    if n < 2:
        return 1.0
    worst = 0.0
    for share in BAND[np.argsort(np.abs(BAND - 0.5))]:  # the middle of the band first
        significant, answered = _paired_outcomes(n, effect, alpha, tests, samples, share * effect)
        worst = max(worst, float(np.mean(~significant & ~answered)))
        if worst > above:
            break
    return worst


def trials_to_answer(
    effect: float,
    at_most: float,
    alpha: float = ALPHA,
    tests: int = 1,
    *,
    most: int = MAX_TRIALS,
) -> int:
    """Return the smallest number of paired trials whose :func:`inconclusive_chance` is
    at most ``at_most``; ConfigError if none up to ``most`` is."""
    _check(effect, alpha, tests)
    _check_share("inconclusive", at_most)
    return _smallest_size(
        lambda n: inconclusive_chance(n, effect, alpha, tests, above=at_most) <= at_most,
        most,
        f"leaves at most {at_most} of the specifications inconclusive at effect={effect}, "
        f"alpha={alpha} over {tests} tests",
    )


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
    _check_share("power", power)
    power_at = power_of(paired)
    return _smallest_size(
        lambda n: power_at(n, effect, alpha, tests) >= power,
        most,
        f"detects effect={effect} with power {power} at alpha={alpha} over {tests} tests",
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
    parser.add_argument(
        "--inconclusive",
        type=float,
        help="paired: the smallest size that leaves at most this chance of an inconclusive "
        "specification, whatever its true effect",
    )
    args = parser.parse_args(argv)
    design = (args.effect, args.alpha, args.tests)
    if args.inconclusive is not None:
        if args.unpaired:
            parser.error("--inconclusive is for paired specifications (no --unpaired)")
        n = trials_to_answer(args.effect, args.inconclusive, args.alpha, args.tests)
        value_at, label = (lambda size: inconclusive_chance(size, *design)), "inconclusive at most"
        sizes = {n - 6, n - 1, n + 6, 26, 52}
        kind = "paired trials"
    else:
        paired = not args.unpaired
        n = trials_needed(args.effect, args.power, args.alpha, args.tests, paired=paired)
        value_at, label = (lambda size: power_of(paired)(size, *design)), "power"
        sizes = {n - 4, n - 2, n + 2, 10, 20, 30, 50}
        kind = "paired trials" if paired else "trials per condition"
    print(f"{n} {kind}: {label} {value_at(n):.3f}")
    for size in sorted({max(2, s) for s in sizes}):
        print(f"  {size:3d} trials: {value_at(size):.3f}")


if __name__ == "__main__":
    main()
