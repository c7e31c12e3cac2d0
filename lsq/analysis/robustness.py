"""How robust a verdict is: the specification curve of a task's LS-Q robustness experiment.

A robustness experiment (``robustness:`` in config.yaml) runs every LS-Q reconstruction
(``variants``) and the tuned Q-learning ``baselines`` on every declared variant of one
task (its problems).  A *specification* is one (problem, variant).  Its effect on a metric
is the variant minus the *best* baseline on that problem (the baseline with the better
mean of that metric: higher, or lower where lower is better), paired by trial: trial i of
every condition runs on the same seed, so the same random first episode (lsq.seeding),
and the difference is taken per trial.  Each effect has a 95% percentile-bootstrap CI
(:func:`lsq.analysis.stats.bootstrap_mean_ci` of the per-trial differences) and a Wilcoxon
signed-rank test (:func:`lsq.analysis.stats.compare`), Holm-corrected within each (problem,
metric): the variants on one problem, as the main experiment's tests.csv corrects within
each (problem, metric).  Each row carries the power of its test (lsq.analysis.power: the
probability of detecting a standardised paired effect of ``power.effect`` at its size
after Holm over its family), the variant's own gain over the random level (does it learn
in this specification?) and whether any baseline learns on the problem (a problem where
none does is a negative control: it shows the task variant gives no signal, and decides
nothing).  Where the test finds no difference, a two one-sided tests (TOST) equivalence
check at the same Bonferroni level asks whether the study excludes a difference of the
size it is powered for (:func:`lsq.analysis.power.equivalent`): such a specification is
answered, "no difference as large as the declared effect", not inconclusive.

:func:`claim_counts` sorts the specifications by cause (holds, fails, no difference of the
declared size, inconclusive, the reading does not learn, the baseline does not learn) by
the rules in ``RULES`` (docs/design.md, "Robustness of the verdicts").

    python -m lsq.analysis.robustness --trials results/stats/swing_robustness/trials.csv \
        --spec '{"variants": [...], "baselines": [...], "analysis": "swing_robustness"}' \
        --output results/stats/swing_robustness/robustness.csv
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import pandas as pd

from lsq import io
from lsq.analysis.power import equivalent, inconclusive_chance, paired_power
from lsq.analysis.stats import ALPHA, analyses, bootstrap_mean_ci, compare, holm

# The claims' metrics (lsq.analysis.stats summaries): claim 2's, claim 3's two loop measures, and
# the end of learning (claim 3's "ends worse" rule): the sustained giant swing, or the
# goal's success rate on the tasks with a goal.  A metric the task lacks gives no row.
METRICS = (
    "learning_reward",
    "stagnant_fraction",
    "greedy_stagnant",
    "giant_swing_at_end",
    "success_at_end",
)
END_METRICS = ("giant_swing_at_end", "success_at_end")
GAIN = "gain_over_random"
BETTER, WORSE, NEITHER = "variant better", "variant worse", "no significant difference"
# The standardised paired effect each test is sized to detect, and the power asked of it
# (a robustness block's ``power``; lsq.analysis.power, docs/design.md).
EFFECT, POWER = 0.8, 0.8
# A specification's outcome, by cause: the claim's rule decides only where both sides learn.
HOLDS, FAILS, INCONCLUSIVE = "holds", "fails", "inconclusive"
NO_EFFECT = "no difference of the declared size"
READING_STILL = "the reading does not learn"
BASELINE_STILL = "the baseline does not learn"
OUTCOMES = (HOLDS, FAILS, NO_EFFECT, INCONCLUSIVE, READING_STILL, BASELINE_STILL)


def lower_is_better(metric: str, analysis: str | None = None) -> bool:
    """Return whether a smaller value of ``metric`` is better (lsq.analysis.stats' Summary) in
    ``analysis``, or in the first analysis that has it."""
    known = analyses()
    for name in [analysis] if analysis else list(known):
        for summary in known[name].summaries:
            if summary.name == metric:
                return summary.lower_is_better
    raise KeyError(f"{metric!r} is not a summary of analysis {analysis or 'any'!r}")


def _paired(block: pd.DataFrame, condition: str, other: str, metric: str) -> pd.DataFrame:
    """Return the trials where both conditions have ``metric``: columns a, b by trial."""
    wide = block[block["condition"].isin([condition, other])].pivot_table(
        index="trial", columns="condition", values=metric
    )
    if condition not in wide or other not in wide:
        return pd.DataFrame(columns=["a", "b"])
    return wide[[condition, other]].dropna().set_axis(["a", "b"], axis=1)


def _gain_ci(block: pd.DataFrame, condition: str) -> tuple[float, float, float]:
    """Return the mean gain over random of one condition on one problem and its 95% CI."""
    if GAIN not in block:
        return np.nan, np.nan, np.nan
    gain = block.loc[block["condition"] == condition, GAIN].to_numpy(dtype=float)
    gain = gain[~np.isnan(gain)]
    if not len(gain):
        return np.nan, np.nan, np.nan
    mean, low, high = bootstrap_mean_ci(gain)
    return float(mean[0]), float(low[0]), float(high[0])


def effects(
    trials: pd.DataFrame,
    variants: list[str],
    baselines: list[str],
    metrics: tuple[str, ...] = METRICS,
    analysis: str | None = None,
    effect: float = EFFECT,
) -> pd.DataFrame:
    """Return one row per (problem, variant, metric): the variant minus the best baseline.

    ``trials``: per-trial summaries (``trials.csv`` of lsq.analysis.stats: problem, condition,
    trial and one column per summary of ``analysis``).  A metric the table lacks, or that
    no trial measured (e.g. no greedy evaluation), gives no row.
    """
    rows = []
    for problem, block in trials.groupby("problem", sort=False):
        gains = {c: _gain_ci(block, c) for c in [*variants, *baselines]}
        learning = [b for b in baselines if gains[b][1] > 0]
        for metric in metrics:
            if metric not in block or block[metric].isna().all():
                continue
            lower = lower_is_better(metric, analysis)
            means = block[block["condition"].isin(baselines)].groupby("condition")[metric].mean()
            means = means.reindex([b for b in baselines if b in means.index]).dropna()
            if means.empty:
                continue
            best = str(means.idxmin() if lower else means.idxmax())  # first of ties
            for variant in variants:
                pair = _paired(block, variant, best, metric)
                if pair.empty:
                    continue
                diff = (pair["a"] - pair["b"]).to_numpy(dtype=float)
                mean, low, high = bootstrap_mean_ci(diff)
                statistic, p = compare(pair["a"].to_numpy(), pair["b"].to_numpy(), paired=True)
                g_mean, g_low, g_high = gains[variant]
                rows.append(
                    {
                        "problem": problem,
                        "variant": variant,
                        "metric": metric,
                        "baseline": best,
                        "variant_mean": float(pair["a"].mean()),
                        "baseline_mean": float(pair["b"].mean()),
                        "diff_mean": float(mean[0]),
                        "diff_sd": float(diff.std(ddof=1)) if len(diff) > 1 else np.nan,
                        "ci_low": float(low[0]),
                        "ci_high": float(high[0]),
                        "statistic": statistic,
                        "p_value": p,
                        "test": "wilcoxon",
                        "n": len(diff),
                        "lower_is_better": lower,
                        "gain_mean": g_mean,
                        "gain_ci_low": g_low,
                        "gain_ci_high": g_high,
                        "baselines_learning": ",".join(learning),
                    }
                )
    out = pd.DataFrame(rows)
    if out.empty:
        return out
    family = out.groupby(["problem", "metric"], sort=False)
    out["p_holm"] = family["p_value"].transform(holm)
    out["holm_family"] = "problem"
    out["tests"] = family["p_value"].transform("size").astype(int)
    # each row's design: its paired trials and the tests of its Holm family
    design = [(int(n), int(m)) for n, m in zip(out["n"], out["tests"], strict=True)]
    out["power"] = [paired_power(n, effect, ALPHA, m) for n, m in design]
    out["power_effect"] = effect
    # the largest chance, whatever the true effect, that a row of this size and family ends
    # neither detected nor excluded (lsq.analysis.power: what a power.inconclusive bounds)
    out["inconclusive_chance"] = [inconclusive_chance(n, effect, ALPHA, m) for n, m in design]
    # the equivalence test alone; the rules read it only where no difference is significant
    out["equivalent"] = equivalent(out["diff_mean"], out["diff_sd"], out["n"], out["tests"], effect)
    better = np.where(out["lower_is_better"], out["diff_mean"] < 0, out["diff_mean"] > 0)
    significant = out["p_holm"] < ALPHA
    out["outcome"] = np.where(significant & better, BETTER, np.where(significant, WORSE, NEITHER))
    out["learns"] = out["gain_ci_low"] > 0
    out["baseline_learns"] = out["baselines_learning"] != ""
    return out


def _gated(rows: dict[str, pd.Series], decide) -> str:
    """Return the cause that stops a specification before its rule, else ``decide(rows)``."""
    first = next(iter(rows.values()))
    if not first["baseline_learns"]:
        return BASELINE_STILL
    if not first["learns"]:
        return READING_STILL
    return decide(rows)


def _learns_faster(rows: dict[str, pd.Series]) -> str:
    """Claim 2 in one specification (its rows by metric)."""
    reward = rows.get("learning_reward")
    if reward is None:
        return "missing"
    if reward["outcome"] == NEITHER and _equivalent(reward):
        return NO_EFFECT
    return {BETTER: HOLDS, WORSE: FAILS}.get(reward["outcome"], INCONCLUSIVE)


def _equivalent(row: pd.Series) -> bool:
    """Return whether the row's comparison excludes a difference of the declared size
    (rows made before the equivalence check have none: not equivalent)."""
    value = row.get("equivalent", False)
    return bool(value) if not pd.isna(value) else False


def _avoids_loops(rows: dict[str, pd.Series]) -> str:
    """Claim 3 in one specification (its rows by metric)."""
    loops = [rows[m] for m in ("stagnant_fraction", "greedy_stagnant") if m in rows]
    if not loops:
        return "missing"
    ends = [rows[m] for m in END_METRICS if m in rows]
    if any(r["outcome"] == WORSE for r in [*loops, *ends]):
        return FAILS
    if any(r["outcome"] == BETTER for r in loops):
        return HOLDS
    if all(_equivalent(r) for r in loops):
        return NO_EFFECT
    return INCONCLUSIVE


# judge (lsq.analysis.claims) -> how one specification decides the claim, once both sides learn.
RULES = {
    "learns_faster": _learns_faster,
    "avoids_stagnant_loops": _avoids_loops,
}
_CAUSES = (
    "; the reading does not learn where its gain over the random level has a 95% CI "
    "not above zero; the baseline does not learn where neither tuned Q-learning's does "
    "(a negative control of the task variant: reported, not counted)"
)
RULE_TEXT = {
    "learns_faster": (
        "where the variant and a tuned baseline learn (gain over the random level, 95% CI "
        "above zero), a specification holds where the variant's learning_reward is "
        "significantly above the best tuned Q-learning's, fails where significantly below, "
        "finds no difference of the declared size where an equivalence test (TOST at the "
        "same Bonferroni level) excludes a standardised difference as large as the one the "
        "study is powered for, and is inconclusive otherwise" + _CAUSES
    ),
    "avoids_stagnant_loops": (
        "where the variant and a tuned baseline learn, a specification holds where the "
        "variant is significantly less stuck than the best tuned Q-learning on at least one "
        "loop measure (stagnant_fraction, greedy_stagnant), significantly more stuck on "
        "neither, and not significantly worse at the end (giant_swing_at_end, or "
        "success_at_end on a task with a goal); fails where it is significantly more stuck "
        "on one measure or significantly worse at the end; finds no difference of the "
        "declared size where the equivalence test excludes one on both loop measures; is "
        "inconclusive otherwise" + _CAUSES
    ),
}


def specifications(robust: pd.DataFrame, judge: str) -> pd.DataFrame:
    """Return one row per specification (problem, variant) with the claim's outcome there
    (one of ``OUTCOMES``), its decisive effects and its power."""
    rule = RULES[judge]
    rows = []
    for (problem, variant), block in robust.groupby(["problem", "variant"], sort=False):
        by_metric = {r["metric"]: r for _, r in block.iterrows()}
        row = {"problem": problem, "variant": variant, "outcome": _gated(by_metric, rule)}
        for metric, r in by_metric.items():
            row[metric] = f"{r['diff_mean']:+.3g} [{r['ci_low']:.3g}, {r['ci_high']:.3g}]"
        row["learns"] = bool(block["learns"].iloc[0])
        row["baseline_learns"] = bool(block["baseline_learns"].iloc[0])
        row["n"] = int(block["n"].iloc[0])
        row["power"] = float(block["power"].iloc[0])
        rows.append(row)
    return pd.DataFrame(rows)


def flips(table: pd.DataFrame) -> dict[str, list[str]] | None:
    """Return the readings that hold and those that fail somewhere, when both exist (the
    verdict flips with the reading), else None."""
    held = list(dict.fromkeys(table.loc[table["outcome"] == HOLDS, "variant"]))
    failed = list(dict.fromkeys(table.loc[table["outcome"] == FAILS, "variant"]))
    if not held or not failed:
        return None
    return {"holds": held, "fails": failed}


def claim_counts(robust: pd.DataFrame, judge: str) -> dict | None:
    """Return the claim's specifications counted by cause (holds, fails, no_effect,
    inconclusive, reading_still, baseline_still; ``specifications``: those where a
    baseline learns, the ones counted), the negative-control problems, the flipping
    readings and the table, or None where the judge has no rule here or there are no
    rows."""
    if judge not in RULES or robust is None or robust.empty:
        return None
    table = specifications(robust, judge)
    outcome = table["outcome"]
    counted = table[outcome != BASELINE_STILL]
    chance = robust.loc[robust["baseline_learns"].astype(bool), "inconclusive_chance"]
    return {
        "holds": int((outcome == HOLDS).sum()),
        "specifications": len(counted),
        "fails": int((outcome == FAILS).sum()),
        "no_effect": int((outcome == NO_EFFECT).sum()),
        "inconclusive": int((outcome == INCONCLUSIVE).sum()),
        "reading_still": int((outcome == READING_STILL).sum()),
        "baseline_still": int((outcome == BASELINE_STILL).sum()),
        "controls": list(dict.fromkeys(table.loc[outcome == BASELINE_STILL, "problem"])),
        "power": float(counted["power"].min()) if len(counted) else float("nan"),
        "trials": int(counted["n"].min()) if len(counted) else 0,
        "inconclusive_chance": float(chance.max()) if len(chance) else float("nan"),
        "effect": float(robust["power_effect"].iloc[0]) if "power_effect" in robust else EFFECT,
        "flips": flips(counted),
        "rule": RULE_TEXT[judge],
        "table": table,
    }


def main(argv: list[str] | None = None) -> None:
    """Command line: the robustness rows of one experiment."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", required=True, help="trials.csv of lsq.analysis.stats")
    parser.add_argument("--spec", required=True, help='JSON: {"variants": [..], "baselines": [..]}')
    parser.add_argument("--output", required=True)
    args = parser.parse_args(argv)
    spec = json.loads(args.spec)
    trials = pd.read_csv(args.trials)
    out = effects(
        trials,
        spec["variants"],
        spec["baselines"],
        analysis=spec.get("analysis"),
        effect=spec.get("effect", EFFECT),
    )
    with io.atomic_path(args.output) as tmp:
        out.to_csv(tmp, index=False)
    print(f"robustness: {len(out)} rows -> {args.output}")


if __name__ == "__main__":
    main()
