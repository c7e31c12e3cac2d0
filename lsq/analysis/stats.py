"""Statistics of one experiment's results table: curves, final values and tests.

    python -m lsq.analysis.stats --analysis bandit --target ls --outdir results/stats/bandit \
        results/tables/bandit.parquet

Writes three tidy CSV files (schema: results/README.md):

- ``curves.csv``: per (problem, condition, time, metric), the mean over trials with a
  95% percentile-bootstrap confidence interval;
- ``final.csv``: per (problem, condition, summary), the mean of a per-trial summary
  (final regret, final reward, episode of the first giant swing, ...) with its CI;
- ``tests.csv``: the target condition against every other one on each problem and
  summary: mean difference with its bootstrap CI, a rank test, Holm-corrected;
- ``trials.csv``: the per-trial summaries themselves.

Bandit trials with the same index share their reward table across conditions (see
:mod:`lsq.seeding`), so bandit comparisons are paired (Wilcoxon signed-rank).  The
giant swing has no task randomness to share, so its comparisons are unpaired
(Mann-Whitney U).

The bootstrap's resampling is a matrix product (OpenBLAS), whose last bits depend on its
thread count.  Snakemake runs this with one (``OPENBLAS_NUM_THREADS=1``, from the rule's
``threads: 1``); to reproduce the CSVs byte for byte by hand, set it too (without it
the intervals differ in the 16th digit).
"""

from __future__ import annotations

import argparse
import functools
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from lsq import io, registry
from lsq.validation import ConfigError

CONFIDENCE = 0.95
BOOTSTRAP_SAMPLES = 2000
BOOTSTRAP_SEED = 12345  # fixed: the intervals are a deterministic function of the data
ALPHA = 1 - CONFIDENCE


@dataclass(frozen=True)
class Summary:
    """One number per trial, e.g. the final regret or the episode of the first giant swing."""

    name: str
    lower_is_better: bool
    compute: Callable[[pd.DataFrame], pd.Series]  # one (problem, condition) -> per trial
    tested: bool = True  # compared between conditions in tests.csv


@dataclass(frozen=True)
class Analysis:
    """How to read one kind of results table: its time axis, curves and summaries."""

    time: str  # the time column
    curves: tuple[str, ...]  # columns shown as mean curves over time
    summaries: tuple[Summary, ...]
    paired: bool  # trials of equal index share their random task (common random numbers)
    holm_family: str  # "problem": Holm within each (problem, metric); "experiment": per metric
    # Curves drawn where the table has them, at the times where they were measured (the
    # greedy evaluations: a few episodes, NaN elsewhere; giant_swing: tables written
    # before the flag existed lack it).
    sparse_curves: tuple[str, ...] = ()


def at_last(column: str, fraction: float = 0.0) -> Callable[[pd.DataFrame], pd.Series]:
    """Return a summary: the mean of ``column`` per trial over the last time points.

    ``fraction=0`` takes the last time point only; otherwise the last ``fraction`` of the
    time points (at least one).
    """

    def compute(rows: pd.DataFrame) -> pd.Series:
        time = "step" if "step" in rows else "episode"
        times = np.sort(rows[time].unique())
        keep = times[-max(1, int(round(fraction * len(times)))) :] if fraction else times[-1:]
        return rows[rows[time].isin(keep)].groupby("trial")[column].mean().astype(float)

    return compute


def at_last_episodes(column: str, count: int) -> Callable[[pd.DataFrame], pd.Series]:
    """Return a summary: the mean of ``column`` per trial over its last ``count`` episodes
    (all of them if it has fewer)."""

    def compute(rows: pd.DataFrame) -> pd.Series:
        times = np.sort(rows["episode"].unique())
        return rows[rows["episode"].isin(times[-count:])].groupby("trial")[column].mean()

    return compute


def last_evaluated(column: str) -> Callable[[pd.DataFrame], pd.Series]:
    """Return a summary: per trial, ``column`` at the last episode where it is not NaN
    (the last greedy evaluation); NaN for a trial, or a table, without one."""

    def compute(rows: pd.DataFrame) -> pd.Series:
        trials = np.sort(rows["trial"].unique())
        if column not in rows:
            return pd.Series(np.nan, index=pd.Index(trials, name="trial"))
        time = "step" if "step" in rows else "episode"
        evaluated = rows[rows[column].notna()].sort_values(time, kind="stable")
        return evaluated.groupby("trial")[column].last().astype(float).reindex(trials)

    return compute


def learning_mean(column: str) -> Callable[[pd.DataFrame], pd.Series]:
    """Return a summary: the mean of ``column`` over the learning (non-random) episodes."""

    def compute(rows: pd.DataFrame) -> pd.Series:
        learning = rows[~rows["random"]] if "random" in rows else rows
        return learning.groupby("trial")[column].mean().astype(float)

    return compute


def random_mean(column: str) -> Callable[[pd.DataFrame], pd.Series]:
    """Return a summary: the mean of ``column`` over the random-action episodes (NaN for a
    trial without one)."""

    def compute(rows: pd.DataFrame) -> pd.Series:
        trials = np.sort(rows["trial"].unique())
        chosen = rows[rows["random"]] if "random" in rows else rows.iloc[:0]
        return chosen.groupby("trial")[column].mean().astype(float).reindex(trials)

    return compute


def gain_over_random(column: str) -> Callable[[pd.DataFrame], pd.Series]:
    """Return a summary: per trial, the learning episodes' mean of ``column`` minus the same
    trial's random-action episodes' (lsq.analysis.claims: whether the target learns at all)."""
    learning, random_level = learning_mean(column), random_mean(column)

    def compute(rows: pd.DataFrame) -> pd.Series:
        return learning(rows) - random_level(rows)

    return compute


def first_swing_episode(rows: pd.DataFrame) -> pd.Series:
    """Return per trial the first episode with a full rotation (episodes + 1 if never).

    Trials that never swing are censored at one past the last episode, which rank tests
    treat correctly as 'later than any observed swing'.
    """
    censored = int(rows["episode"].max()) + 1
    swung = rows[rows["rotations"] > 0].groupby("trial")["episode"].min()
    return swung.reindex(np.sort(rows["trial"].unique()), fill_value=censored).astype(float)


def first_success_episode(rows: pd.DataFrame) -> pd.Series:
    """Return per trial the first episode flagged ``success`` (the acrobot's tip held in
    the target, lsq.metrics), censored at one past the last episode like
    ``first_swing_episode``."""
    censored = int(rows["episode"].max()) + 1
    reached = rows[rows["success"].astype(bool)].groupby("trial")["episode"].min()
    return reached.reindex(np.sort(rows["trial"].unique()), fill_value=censored).astype(float)


def first_giant_swing_episode(rows: pd.DataFrame) -> pd.Series:
    """Return per trial the first giant-swing episode (``giant_swing`` flag of
    lsq.metrics: sustained one-way rotation over the episode's last quarter),
    censored at one past the last episode like ``first_swing_episode``."""
    censored = int(rows["episode"].max()) + 1
    trials = np.sort(rows["trial"].unique())
    if "giant_swing" not in rows:
        return pd.Series(np.nan, index=pd.Index(trials, name="trial"))
    swung = rows[rows["giant_swing"].astype(bool)].groupby("trial")["episode"].min()
    return swung.reindex(trials, fill_value=censored).astype(float)


def giant_swing_at_end(fraction: float) -> Callable[[pd.DataFrame], pd.Series]:
    """Return a summary: per trial 1.0 if at least half of its last ``fraction`` of
    episodes (at least one) are giant-swing episodes, else 0.0; its mean over trials is
    the fraction of trials that end the run in a sustained giant swing.  Half, not all:
    an epsilon-greedy agent's exploration may break an occasional episode's swing."""
    share = at_last("giant_swing", fraction)

    def compute(rows: pd.DataFrame) -> pd.Series:
        if "giant_swing" not in rows:
            trials = np.sort(rows["trial"].unique())
            return pd.Series(np.nan, index=pd.Index(trials, name="trial"))
        return (share(rows) >= 0.5).astype(float)

    return compute


def late_slope(column: str, fraction: float) -> Callable[[pd.DataFrame], pd.Series]:
    """Return a summary: per trial, the least-squares slope of ``column`` against time
    over the last ``fraction`` of the time points (at least two; NaN with fewer).

    Whether a learning curve has levelled off: a mean slope whose CI lies above zero
    means the condition was still improving when the run ended.
    """

    def compute(rows: pd.DataFrame) -> pd.Series:
        time = "step" if "step" in rows else "episode"
        times = np.sort(rows[time].unique())
        trials = np.sort(rows["trial"].unique())
        if len(times) < 2:
            return pd.Series(np.nan, index=pd.Index(trials, name="trial"))
        keep = times[-max(2, int(round(fraction * len(times)))) :]
        wide = rows[rows[time].isin(keep)].pivot(index="trial", columns=time, values=column)
        x = wide.columns.to_numpy(dtype=float)
        y = wide.to_numpy(dtype=float)
        x = x - x.mean()
        slope = (y - y.mean(axis=1, keepdims=True)) @ x / (x @ x)
        return pd.Series(slope, index=wide.index).reindex(trials)

    return compute


FINAL_FRACTION = 0.1  # the giant swing's "end of learning": the last 10% of episodes
LATE_FRACTION = 0.25  # the last quarter of episodes, for the slope of the learning curve

SUCCESS_WINDOW = 10
# Every per-trial summary, by name (a task's analysis names the ones it has, lsq.registry).
SUMMARIES = {
    summary.name: summary
    for summary in (
        # the bandits'
        Summary("regret", True, at_last("regret")),
        Summary("accuracy", False, at_last("accuracy"), tested=False),
        # the learning summaries of every lockstep domain (the reward's)
        Summary("final_reward", False, at_last("reward", FINAL_FRACTION)),
        Summary("learning_reward", False, learning_mean("reward")),
        Summary("random_reward", False, random_mean("reward"), tested=False),
        Summary("gain_over_random", False, gain_over_random("reward"), tested=False),
        # the giant swing's rotations
        Summary("first_swing_episode", True, first_swing_episode),
        Summary("stagnant_fraction", True, learning_mean("stagnant")),
        Summary("swinging_at_end", False, at_last("swinging", FINAL_FRACTION), tested=False),
        Summary("giant_swing_at_end", False, giant_swing_at_end(FINAL_FRACTION)),
        Summary("first_giant_swing_episode", True, first_giant_swing_episode),
        # the loops': the values', the late slope's and the greedy evaluations'
        Summary("q_change", True, learning_mean("q_change"), tested=False),
        Summary("late_slope", False, late_slope("reward", LATE_FRACTION), tested=False),
        Summary("greedy_stagnant", True, last_evaluated("greedy_stagnant")),
        Summary("greedy_reward", False, last_evaluated("greedy_reward"), tested=False),
        # a goal's: the first success (tip held in the target), the success rate at the
        # end and over the last 10 episodes (the learnability criterion's,
        # docs/acrobot_v1.md)
        Summary("first_success_episode", True, first_success_episode),
        Summary("success_at_end", False, at_last("success", FINAL_FRACTION)),
        Summary("greedy_success", False, last_evaluated("greedy_success"), tested=False),
        Summary(
            "success_last_10", False, at_last_episodes("success", SUCCESS_WINDOW), tested=False
        ),
        # episodes that end early: their lengths
        Summary("learning_steps", True, learning_mean("steps"), tested=False),
        Summary("final_steps", True, at_last("steps", FINAL_FRACTION), tested=False),
    )
}


def summaries_named(names: tuple[str, ...]) -> tuple[Summary, ...]:
    """Return the summaries ``names`` of ``SUMMARIES``, in order."""
    unknown = [name for name in names if name not in SUMMARIES]
    if unknown:
        raise ValueError(f"summaries {unknown} are not among lsq.analysis.stats.SUMMARIES")
    return tuple(SUMMARIES[name] for name in names)


BANDIT_SUMMARIES = summaries_named(("regret", "accuracy"))
SWING_SUMMARIES = summaries_named(registry.analyses()["swing"].summaries)  # the giant swing's


@functools.lru_cache(maxsize=8)
def _analyses(specs: tuple[registry.AnalysisSpec, ...]) -> dict[str, Analysis]:
    return {
        spec.name: Analysis(
            spec.time,
            spec.curves,
            summaries_named(spec.summaries),
            spec.paired,
            spec.holm_family,
            sparse_curves=spec.sparse_curves,
        )
        for spec in specs
    }


def analyses() -> dict[str, Analysis]:
    """Return {name: Analysis} of every analysis that ``lsq.registry`` declares (each
    task's, then the shared ones; also the module attribute ``ANALYSES``)."""
    return _analyses(tuple(registry.analyses().values()))


def check_analysis(name, where: str) -> None:
    """Raise ConfigError if ``name`` is no analysis (naming its new name if renamed)."""
    message = registry.renamed("analysis", name, registry.RENAMED_ANALYSES)
    if message:
        raise ConfigError(f"{where}: {message}")
    known = analyses()
    if name not in known:
        raise ConfigError(f"{where}: analysis={name!r} is not one of {sorted(known)}")


def __getattr__(name: str):
    if name == "ANALYSES":
        return analyses()
    raise AttributeError(f"module 'lsq.analysis.stats' has no attribute {name!r}")


@functools.lru_cache(maxsize=8)
def resampling_weights(sizes: tuple[int, ...], samples: int, seed: int) -> tuple[np.ndarray, ...]:
    """Return, per group size in ``sizes``, multinomial bootstrap weights [samples, n] / n.

    Drawn from one Generator seeded with ``seed``, group after group, so the weights (and
    every interval) are a deterministic function of the sizes.  Cached, read-only: drawing
    them costs ~0.1 s for 1000 trials, far more than using them.
    """
    rng = np.random.default_rng(seed)
    out = []
    for n in sizes:
        weights = rng.multinomial(n, np.full(n, 1.0 / n), size=samples) / n
        weights.flags.writeable = False
        out.append(weights)
    return tuple(out)


def bootstrap_mean_ci(
    values: np.ndarray, *, samples: int = BOOTSTRAP_SAMPLES, seed: int = BOOTSTRAP_SEED
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return mean, CI low, CI high over axis 0 of ``values`` [trials, points].

    Percentile bootstrap: resample trials with replacement ``samples`` times, done as
    one matrix product of multinomial resampling weights with the data.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        values = values[:, None]
    n = values.shape[0]
    mean = values.mean(axis=0)
    if n < 2:
        return mean, mean.copy(), mean.copy()
    (weights,) = resampling_weights((n,), samples, seed)
    means = weights @ values
    low, high = np.quantile(means, [ALPHA / 2, 1 - ALPHA / 2], axis=0)
    return mean, low, high


def holm(p_values: np.ndarray) -> np.ndarray:
    """Return Holm's step-down adjusted p-values (family-wise error control)."""
    p = np.asarray(p_values, dtype=float)
    order = np.argsort(p)
    m = len(p)
    adjusted = np.empty(m)
    running = 0.0
    for rank, index in enumerate(order):
        running = max(running, (m - rank) * p[index])
        adjusted[index] = min(1.0, running)
    return adjusted


def compare(target: np.ndarray, other: np.ndarray, paired: bool) -> tuple[float, float]:
    """Return (statistic, two-sided p): Wilcoxon signed-rank if paired, else Mann-Whitney U."""
    # imported here: scipy.stats takes 1.3 s to import, and the trajectories, figures and
    # report jobs read this module's tables without testing anything
    from scipy import stats as scipy_stats

    target, other = np.asarray(target, float), np.asarray(other, float)
    if paired:
        diff = target - other
        if len(diff) < 2 or np.allclose(diff, 0):
            return 0.0, 1.0
        result = scipy_stats.wilcoxon(diff, zero_method="zsplit")
    else:
        if min(len(target), len(other)) < 2 or np.ptp(np.r_[target, other]) == 0:
            return 0.0, 1.0
        result = scipy_stats.mannwhitneyu(target, other, alternative="two-sided")
    return float(result.statistic), float(result.pvalue)


def difference_ci(
    target: np.ndarray, other: np.ndarray, paired: bool
) -> tuple[float, float, float]:
    """Return the mean difference target - other and its 95% bootstrap CI."""
    if paired:
        mean, low, high = bootstrap_mean_ci(target - other)
        return mean[0], low[0], high[0]
    # independent resamples of the two groups: the CI of the difference from both
    t_weights, o_weights = resampling_weights(
        (len(target), len(other)), BOOTSTRAP_SAMPLES, BOOTSTRAP_SEED
    )
    t_means, o_means = t_weights @ target, o_weights @ other
    low, high = np.quantile(t_means - o_means, [ALPHA / 2, 1 - ALPHA / 2])
    return float(target.mean() - other.mean()), float(low), float(high)


def curves(table: pd.DataFrame, analysis: Analysis) -> pd.DataFrame:
    """Return the mean curve with its bootstrap CI of each metric per problem, condition."""
    rows = []
    for (problem, condition), group in table.groupby(["problem", "condition"], sort=False):
        for metric in analysis.curves + analysis.sparse_curves:
            if metric not in group:
                continue
            wide = group.pivot(index="trial", columns=analysis.time, values=metric).sort_index()
            if metric in analysis.sparse_curves:
                wide = wide.dropna(axis=1, how="all")
                if wide.empty:
                    continue
            mean, low, high = bootstrap_mean_ci(wide.to_numpy(dtype=float))
            rows.append(
                pd.DataFrame(
                    {
                        "problem": problem,
                        "condition": condition,
                        analysis.time: wide.columns.to_numpy(),
                        "metric": metric,
                        "mean": mean,
                        "ci_low": low,
                        "ci_high": high,
                        "n": len(wide),
                    }
                )
            )
    return pd.concat(rows, ignore_index=True)


def summaries(table: pd.DataFrame, analysis: Analysis) -> pd.DataFrame:
    """Return one row per (problem, condition, trial) with every summary of the analysis."""
    rows = []
    for (problem, condition), group in table.groupby(["problem", "condition"], sort=False):
        frame = pd.DataFrame({s.name: s.compute(group) for s in analysis.summaries})
        frame.index.name = "trial"
        rows.append(frame.reset_index().assign(problem=problem, condition=condition))
    return pd.concat(rows, ignore_index=True)


def finals(per_trial: pd.DataFrame, analysis: Analysis) -> pd.DataFrame:
    """Return the mean, CI and median of each summary per (problem, condition)."""
    rows = []
    for (problem, condition), group in per_trial.groupby(["problem", "condition"], sort=False):
        for summary in analysis.summaries:
            values = group[summary.name].to_numpy(dtype=float)
            values = values[~np.isnan(values)]  # e.g. no greedy evaluation in this run
            if len(values) == 0:
                continue
            mean, low, high = bootstrap_mean_ci(values)
            rows.append(
                {
                    "problem": problem,
                    "condition": condition,
                    "metric": summary.name,
                    "mean": mean[0],
                    "ci_low": low[0],
                    "ci_high": high[0],
                    "median": float(np.median(values)),
                    "n": len(values),
                }
            )
    return pd.DataFrame(rows)


def targets_of(target: str | list[str] | tuple[str, ...] | None) -> list[str]:
    """Return an experiment's targets: ``target`` is one condition, a list of them, or a
    comma-separated string (the command line's ``--target a,b``)."""
    if not target:
        return []
    if isinstance(target, str):
        return [t for t in target.split(",") if t]
    return list(target)


# The columns of tests.csv, in order: written even when it has no row (an experiment
# without a target, a run in which no pair was measured), so that every reader finds them.
TESTS_COLUMNS = (
    "problem",
    "metric",
    "target",
    "other",
    "diff_mean",
    "ci_low",
    "ci_high",
    "statistic",
    "p_value",
    "test",
    "n",
    "lower_is_better",
    "p_holm",
    "holm_family",
    "outcome",
)


def no_tests() -> pd.DataFrame:
    """Return the tests table without a row: its columns only (``TESTS_COLUMNS``)."""
    return pd.DataFrame(columns=list(TESTS_COLUMNS))


def tests(per_trial: pd.DataFrame, analysis: Analysis, target: str | list[str]) -> pd.DataFrame:
    """Return the comparison of each target against every other condition, per summary.

    With several targets, each is compared with every condition except the targets listed
    before it (that pair is already in, the other way round); Holm's families then hold
    every target's tests.  Without a comparison, the table has its columns and no row.
    """
    rows = []
    targets = targets_of(target)
    for summary in [s for s in analysis.summaries if s.tested]:
        wide = per_trial.pivot_table(
            index=["problem", "trial"], columns="condition", values=summary.name
        )
        for problem, block in wide.groupby(level="problem", sort=False):
            for rank, target_name in enumerate(targets):
                if target_name not in block:
                    continue
                done = set(targets[: rank + 1])
                for other in [c for c in block.columns if c not in done]:
                    pair = block[[target_name, other]].dropna() if analysis.paired else block
                    t = pair[target_name].dropna().to_numpy(dtype=float)
                    o = pair[other].dropna().to_numpy(dtype=float)
                    if len(t) == 0 or len(o) == 0:  # not measured in this run
                        continue
                    diff, low, high = difference_ci(t, o, analysis.paired)
                    statistic, p = compare(t, o, analysis.paired)
                    rows.append(
                        {
                            "problem": problem,
                            "metric": summary.name,
                            "target": target_name,
                            "other": other,
                            "diff_mean": diff,
                            "ci_low": low,
                            "ci_high": high,
                            "statistic": statistic,
                            "p_value": p,
                            "test": "wilcoxon" if analysis.paired else "mannwhitneyu",
                            "n": min(len(t), len(o)),
                            "lower_is_better": summary.lower_is_better,
                        }
                    )
    if not rows:
        return no_tests()
    out = pd.DataFrame(rows)
    family = ["problem", "metric"] if analysis.holm_family == "problem" else ["metric"]
    out["p_holm"] = out.groupby(family, sort=False)["p_value"].transform(holm)
    out["holm_family"] = analysis.holm_family
    better = np.where(out["lower_is_better"], out["diff_mean"] < 0, out["diff_mean"] > 0)
    significant = out["p_holm"] < ALPHA
    out["outcome"] = np.where(
        significant & better,
        "target better",
        np.where(significant, "target worse", "no significant difference"),
    )
    return out[list(TESTS_COLUMNS)]


def typical_trials(per_trial: pd.DataFrame, summary: str = "final_reward") -> pd.Series:
    """Return, per condition, the trial whose ``summary`` is the median (lower middle).

    This is the 'typical trial' of the paper's Fig. 4 (left): neither the best nor the
    worst, but the one in the middle of the ranking by final performance.
    """
    chosen = {}
    for condition, group in per_trial.groupby("condition", sort=False):
        ranked = group.sort_values([summary, "trial"], kind="stable").reset_index(drop=True)
        chosen[condition] = int(ranked.loc[(len(ranked) - 1) // 2, "trial"])
    return pd.Series(chosen, name="trial")


def read_stats(directory: str | os.PathLike) -> dict[str, pd.DataFrame]:
    """Return the statistics tables of one experiment; an unreadable file names itself.

    A tests table without a row has ``TESTS_COLUMNS`` (also one written, before they were
    kept, as an empty file)."""
    out = {}
    for name in ("curves", "final", "tests", "trials", "robustness"):
        path = Path(directory) / f"{name}.csv"
        if name == "robustness" and not path.is_file():  # only a robustness experiment's
            continue
        try:
            out[name] = pd.read_csv(path)
        except pd.errors.EmptyDataError:
            out[name] = no_tests() if name == "tests" else pd.DataFrame()
        except Exception as error:
            raise io.ResultsFileError(f"{path}: unreadable statistics file ({error})") from error
    return out


def analyse(
    table: pd.DataFrame, analysis_name: str, target: str | list[str]
) -> dict[str, pd.DataFrame]:
    """Return the curves, finals and tests tables of one experiment."""
    check_analysis(analysis_name, "lsq.analysis.stats")
    analysis = analyses()[analysis_name]
    required = {"problem", "condition", "trial", analysis.time, *analysis.curves}
    missing = required - set(table.columns)
    if missing:
        raise io.ResultsFileError(f"results table lacks columns {sorted(missing)}")
    if "rotations" in table:  # a giant swing in the episode
        table = table.assign(swinging=(table["rotations"] > 0).astype(float))
    if "giant_swing" in table:  # a sustained giant swing: a fraction of trials per episode
        table = table.assign(giant_swing=table["giant_swing"].astype(float))
    if "success" in table:  # the acrobot's success: a fraction of trials per episode
        table = table.assign(success=table["success"].astype(float))
    per_trial = summaries(table, analysis)
    return {
        "curves": curves(table, analysis),
        "final": finals(per_trial, analysis),
        "tests": tests(per_trial, analysis, target) if targets_of(target) else no_tests(),
        "trials": per_trial,
    }


def main(argv: list[str] | None = None) -> None:
    """Command line: statistics of one experiment."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--analysis", required=True, choices=sorted(analyses()))
    parser.add_argument("--target", default="", help="a condition, or several: a,b")
    parser.add_argument("--outdir", required=True)
    parser.add_argument("table")
    args = parser.parse_args(argv)
    table = io.read_table(args.table)
    outputs = analyse(table, args.analysis, args.target)
    for name, frame in outputs.items():
        with io.atomic_path(Path(args.outdir) / f"{name}.csv") as tmp:
            frame.to_csv(tmp, index=False)
    print(f"stats of {len(table)} rows -> {args.outdir}")


if __name__ == "__main__":
    main()
