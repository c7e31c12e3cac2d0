"""Verdicts on the paper's claims, computed from the statistics of this run.

Each claim in ``config/config.yaml`` names a judge and the experiments that are its
evidence.  A judge reads those experiments' statistics and returns a :class:`Verdict`:
one of ``replicates``, ``partly replicates``, ``does not replicate`` or ``not run yet``,
the numbers it rests on, and the rule that turned them into the verdict.  Nothing here
is written by hand per run: change the data and the verdict follows.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from lsq import precision, registry

SIGNIFICANCE = 0.05

REPLICATES = "replicates"
PARTLY = "partly replicates"
FAILS = "does not replicate"
NOT_RUN = "not run yet"
NOT_TESTABLE = "not testable: the target does not learn"
# claim 4: a sweep whose baseline learns at no more than half its settings shows nothing
NO_BASELINE_LEARNING = "not testable: the baseline does not learn"


@dataclass
class Evidence:
    """The statistics of one experiment, as the report has read them."""

    name: str
    analysis: str
    tests: pd.DataFrame
    final: pd.DataFrame
    curves: pd.DataFrame
    arms: dict[str, int] = field(default_factory=dict)  # problem -> number of arms (bandits)
    # per-trial summaries (trials.csv): claim 4's gain from tuning reads them
    trials: pd.DataFrame = field(default_factory=pd.DataFrame)
    # a robustness experiment's specifications (robustness.csv, lsq.analysis.robustness)
    robustness: pd.DataFrame = field(default_factory=pd.DataFrame)


@dataclass
class Verdict:
    """A claim's verdict, the sentence that explains it and the rule behind it."""

    verdict: str
    summary: str
    rule: str
    details: pd.DataFrame = field(default_factory=pd.DataFrame)
    # Each condition's gain over the random-action level, where the judge is gated on it.
    learning: str = ""
    # How robust the verdict is (lsq.analysis.summary.robustness_text): a mapping with holds,
    # specifications, fails (and the other causes of lsq.analysis.robustness.claim_counts, rule,
    # table), or a sentence; None: no line.
    robustness: dict | str | None = None


def families(claims: dict[str, dict]) -> dict[str, list[str]]:
    """Return {head: [head, member, ...]} of the claims in config order.

    A claim with ``family: <id>`` is that claim on another task (its ``task`` names the
    task); a claim without ``family`` heads its own family, of one claim until another
    names it.  The config's checks (:func:`check_families`) refuse anything else.
    """
    out: dict[str, list[str]] = {}
    for claim_id, claim in claims.items():
        head = claim.get("family") or claim_id
        out.setdefault(head, []).append(claim_id)
    # a head comes first in its family even where a member is written before it
    return {head: [head, *(m for m in ids if m != head)] for head, ids in out.items()}


def check_families(claims: dict[str, dict]) -> None:
    """Raise ConfigError naming the key if a claim's ``family`` is not another claim that
    heads its own family with the same judge, or a family of several claims lacks a
    ``task`` (or repeats one)."""
    from lsq.validation import ConfigError

    for claim_id, claim in claims.items():
        head = claim.get("family")
        if head is None:
            continue
        key = f"claims.{claim_id}.family"
        if head == claim_id or head not in claims:
            raise ConfigError(f"{key}={head!r} is not another claim (claims: {sorted(claims)})")
        if claims[head].get("family") is not None:
            raise ConfigError(
                f"{key}={head!r} is itself in {claims[head]['family']!r}'s family: name the "
                "claim that heads it"
            )
        if claim.get("judge") != claims[head].get("judge"):
            raise ConfigError(
                f"{key}={head!r}: its judge {claim.get('judge')!r} is not the family's "
                f"{claims[head].get('judge')!r} (a member is the same claim on another task)"
            )
    for ids in families(claims).values():
        if len(ids) == 1:
            continue
        seen: dict[str, str] = {}
        for claim_id in ids:
            task = claims[claim_id].get("task")
            key = f"claims.{claim_id}.task"
            if not task:
                raise ConfigError(f"{key} is missing: every claim of a family names its task")
            if task in seen:
                raise ConfigError(f"{key}={task!r} is also {seen[task]!r}'s task in its family")
            seen[task] = claim_id


def not_run(claim: dict, evidence: dict[str, Evidence]) -> Verdict:
    """Return 'not run yet': the claim's experiments are not part of this pipeline yet."""
    return Verdict(NOT_RUN, "Its experiments are not in this run.", "—")


def _pairs(claim: dict, evidence: dict[str, Evidence]) -> pd.DataFrame:
    rows = []
    for name in claim["experiments"]:
        if name not in evidence:
            continue
        tests = evidence[name].tests
        if tests.empty:
            continue
        chosen = tests[(tests["target"] == claim["target"]) & (tests["other"] == claim["baseline"])]
        chosen = chosen.assign(experiment=name)
        chosen["arms"] = chosen["problem"].map(evidence[name].arms)
        rows.append(chosen)
    return pd.concat(rows, ignore_index=True) if rows else pd.DataFrame()


def bandit_target_vs_baseline(claim: dict, evidence: dict[str, Evidence]) -> Verdict:
    """Judge 'target beats baseline on two-armed bandits' over every 2-armed problem run.

    Rule: on the two-armed problems (fixed, grid and drawn-at-random), count where the
    target's final regret is Holm-significantly lower (win), higher (loss) or neither.
    replicates: wins on at least two thirds of the problems and no loss;
    does not replicate: more losses than wins;
    partly replicates: anything in between.
    """
    pairs = _pairs(claim, evidence)
    if pairs.empty:
        return Verdict(NOT_RUN, "No comparison of these conditions was found.", "—")
    two = pairs[pairs["arms"] == 2]
    if two.empty:
        return Verdict(NOT_RUN, "No two-armed problem was run.", "—")
    wins = int((two["outcome"] == "target better").sum())
    losses = int((two["outcome"] == "target worse").sum())
    ties = len(two) - wins - losses
    n = len(two)
    if wins >= 2 * n / 3 and losses == 0:
        verdict = REPLICATES
    elif losses > wins:
        verdict = FAILS
    else:
        verdict = PARTLY
    target, baseline = claim["target"], claim["baseline"]
    summary = (
        f"On {n} two-armed problems, {target} had significantly lower final regret than "
        f"{baseline} on {wins}, significantly higher on {losses}, and no significant "
        f"difference on {ties} (paired Wilcoxon, Holm-corrected, p < {SIGNIFICANCE})."
    )
    lost = two[two["outcome"] == "target worse"]["problem"].tolist()
    if lost:
        summary += f" It loses on: {', '.join(lost)}."
    columns = [
        "experiment",
        "problem",
        "arms",
        "diff_mean",
        "ci_low",
        "ci_high",
        "p_holm",
        "outcome",
    ]
    details = pairs[columns].sort_values(["experiment", "problem"])
    return Verdict(verdict, summary, _rule(bandit_target_vs_baseline), details)


def _outcome(tests: pd.DataFrame, metric: str, target: str, baseline: str) -> pd.Series | None:
    rows = tests[
        (tests["metric"] == metric) & (tests["target"] == target) & (tests["other"] == baseline)
    ]
    return None if rows.empty else rows.iloc[0]


def first_metric(claim: dict) -> str:
    """Return the summary that times the first success in claims 2 and 3: the claim's
    ``first`` key (the acrobot's first_success_episode), by default the giant swing's
    first_swing_episode."""
    return claim.get("first", "first_swing_episode")


def _learning_tests(claim: dict, evidence: dict[str, Evidence]) -> pd.DataFrame:
    frames = [
        evidence[n].tests.assign(experiment=n)
        for n in claim["experiments"]
        if n in evidence and not evidence[n].tests.empty
    ]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def _describe(row: pd.Series) -> str:
    return (
        f"{row['metric']}: {row['target']} − {row['other']} = "
        f"{precision.with_ci(row['diff_mean'], row['ci_low'], row['ci_high'])}, "
        f"Holm p = {row['p_holm']:.2g} ({row['outcome']})"
    )


def levelling(final: pd.DataFrame, conditions: list[str] | None = None) -> str:
    """Return a sentence on whether each condition's learning curve had levelled off.

    Read from the ``late_slope`` summary (lsq.analysis.stats): the mean per-trial slope of the
    reward over the last quarter of episodes, with its 95% CI. Empty if it is missing.
    """
    rows = final[final["metric"] == "late_slope"].dropna(subset=["mean", "ci_low", "ci_high"])
    if conditions is not None:
        rows = rows[rows["condition"].isin(conditions)]
    if rows.empty:
        return ""
    parts = []
    for row in rows.itertuples():
        state = (
            "still rising"
            if row.ci_low > 0
            else "still falling"
            if row.ci_high < 0
            else "level (CI includes 0)"
        )
        where = "" if row.problem == "default" else f" on {row.problem}"
        parts.append(
            f"{row.condition}{where} {state}, "
            f"{precision.with_ci(row.mean, row.ci_low, row.ci_high, sign=True)} per episode"
        )
    return (
        "Has the learning curve levelled off? Slope of the reward over the last quarter "
        "of episodes, mean and 95% CI over trials (not corrected for the number of "
        "conditions): " + "; ".join(parts) + "."
    )


def learns_faster(claim: dict, evidence: dict[str, Evidence]) -> Verdict:
    """Judge 'target learns the giant swing faster than baseline'.

    Rule: learning speed is the mean reward per episode over all learning episodes
    (the area under the learning curve, learning_reward). replicates: learning_reward
    significantly higher and final_reward not significantly lower; partly replicates:
    learning_reward not significantly higher, but the first giant swing significantly
    earlier or final_reward significantly higher; does not replicate: otherwise.
    """
    tests = _learning_tests(claim, evidence)
    target, baseline = claim["target"], claim["baseline"]
    if tests.empty:
        return Verdict(NOT_RUN, "No comparison of these conditions was found.", "—")
    auc = _outcome(tests, "learning_reward", target, baseline)
    final = _outcome(tests, "final_reward", target, baseline)
    first = _outcome(tests, first_metric(claim), target, baseline)
    if auc is None or final is None or first is None:
        return Verdict(NOT_RUN, "The learning summaries are missing.", "—")
    if auc["outcome"] == "target better" and final["outcome"] != "target worse":
        verdict = REPLICATES
    elif "target better" in (first["outcome"], final["outcome"]):
        verdict = PARTLY
    else:
        verdict = FAILS
    summary = "; ".join(_describe(r) for r in (auc, final, first)) + "."
    finals = [evidence[n].final for n in claim["experiments"] if n in evidence]
    late = levelling(pd.concat(finals), [target, baseline]) if finals else ""
    if late:
        summary += " " + late
    outcome = (
        _context(pd.concat(finals), [target, baseline], GIANT_SWING_SUMMARIES) if finals else ""
    )
    if outcome:
        summary += f" Sustained giant swing (not part of the rule), means: {outcome}."
    return Verdict(verdict, summary, _rule(learns_faster), pd.DataFrame([auc, final, first]))


# The two measures of being stuck (lsq.analysis.stats summaries), and how the verdicts name them.
STAGNANT_MEASURES = {
    "stagnant_fraction": "during learning",
    "greedy_stagnant": "under the greedy policy at the end",
}


def avoids_stagnant_loops(claim: dict, evidence: dict[str, Evidence]) -> Verdict:
    """Judge 'baseline gets caught in stagnant loops; target avoids or escapes them'.

    Rule: being stuck is measured two ways (lsq.metrics' detector): stagnant_fraction,
    the fraction of a trial's learning episodes flagged (the executed actions, exploration
    included), and greedy_stagnant, the fraction of trials whose last greedy evaluation
    episode (exploration off) is flagged, where the run has one. The premise holds if on
    at least one measure the baseline's mean has a 95% CI above zero. replicates: premise
    holds, the target is significantly lower on every measure where the premise holds,
    and its first giant swing is not significantly later; partly replicates: the premise
    holds and the target is significantly lower on one such measure or swings
    significantly sooner; does not replicate: otherwise (including when the baseline
    shows no loops on either measure). The end gate: where the target ends significantly
    worse than any of the claim's baselines (final_reward, giant_swing_at_end, or
    success_at_end on a task with a goal), fewer loops or a sooner first success earn no
    credit and the claim does not replicate: avoiding loops by doing worse is not what the
    paper claims.
    """
    tests = _learning_tests(claim, evidence)
    target, baseline = claim["target"], claim["baseline"]
    first_name = first_metric(claim)
    measured = {
        m: row
        for m in (first_name, *STAGNANT_MEASURES)
        if not tests.empty and (row := _outcome(tests, m, target, baseline)) is not None
    }
    first = measured.pop(first_name, None)
    if first is None or "stagnant_fraction" not in measured:
        return Verdict(NOT_RUN, "No comparison of these conditions was found.", "—")
    finals = pd.concat(
        [evidence[n].final.assign(experiment=n) for n in claim["experiments"] if n in evidence]
    )
    parts, stuck = [], []
    for metric in measured:
        base = finals[(finals["condition"] == baseline) & (finals["metric"] == metric)]
        if base.empty:
            parts.append(f"{baseline}'s {metric} missing")
            continue
        level = base.iloc[0]
        present = bool(level["ci_low"] > 0)
        if present:
            stuck.append(metric)
        parts.append(
            f"{baseline}'s {metric} ({STAGNANT_MEASURES[metric]}) "
            f"{precision.with_ci(level['mean'], level['ci_low'], level['ci_high'])} "
            f"({'loops present' if present else 'no loops detected'})"
        )
    lower = [m for m in stuck if measured[m]["outcome"] == "target better"]
    not_later = first["outcome"] != "target worse"
    if stuck and len(lower) == len(stuck) and not_later:
        verdict = REPLICATES
    elif stuck and (lower or first["outcome"] == "target better"):
        verdict = PARTLY
    else:
        verdict = FAILS
    rows = [*measured.values(), first]
    summary = "; ".join(parts + [_describe(r) for r in rows]) + "."
    worse = [
        (other, rows)
        for other in dict.fromkeys([baseline, *claim.get("baselines", ())])
        if (rows := _ends_worse(tests, target, other))
    ]
    if worse:
        verdict = FAILS
        summary += (
            f" But {target} ends worse than "
            + "; and than ".join(
                f"{other} (" + "; ".join(_describe(r) for r in rows) + ")" for other, rows in worse
            )
            + ": avoiding loops by doing worse is not what the paper claims, so the claim "
            "does not replicate."
        )
    context = _context(finals, [target, baseline], CONTEXT_SUMMARIES)
    if context:
        summary += f" For context (not part of the rule), means: {context}."
    return Verdict(verdict, summary, _rule(avoids_stagnant_loops), pd.DataFrame(rows))


# Where the target ends worse than a baseline, claim 3 does not replicate (its end gate):
# the final reward, and the end of learning as the specification curve reads it
# (lsq.analysis.robustness.END_METRICS: the sustained giant swing, or a goal's success rate).
ENDS_WORSE_MEASURES = ("final_reward", "giant_swing_at_end", "success_at_end")


def _ends_worse(tests: pd.DataFrame, target: str, baseline: str) -> list[pd.Series]:
    """Return the comparisons of ``ENDS_WORSE_MEASURES`` where the target is significantly
    worse than the baseline (Holm-corrected, as in tests.csv)."""
    rows = [_outcome(tests, m, target, baseline) for m in ENDS_WORSE_MEASURES]
    return [r for r in rows if r is not None and r["outcome"] == "target worse"]


# Shown beside claim 3's verdict: a policy can avoid loops without swinging well.
# The sustained giant swing (lsq.metrics' giant_swing flag; lsq.analysis.stats): beside the
# rewards of claims 2 and 3, whether anyone learns the behaviour the paper studies.
GIANT_SWING_SUMMARIES = ("giant_swing_at_end", "first_giant_swing_episode")
CONTEXT_SUMMARIES = ("greedy_reward", "swinging_at_end", *GIANT_SWING_SUMMARIES)


def _context(finals: pd.DataFrame, conditions: list[str], metrics: tuple[str, ...]) -> str:
    """Return "metric: a x, b y; ..." of the conditions' means, for the metrics present."""
    parts = []
    for metric in metrics:
        rows = finals[finals["metric"] == metric].set_index("condition")["mean"]
        if all(c in rows.index for c in conditions):
            parts.append(f"{metric} " + ", ".join(f"{c} {rows[c]:.3g}" for c in conditions))
    return "; ".join(parts)


def relative_range(means: pd.Series, random_level: float) -> float:
    """Return a condition's relative range over a sweep's settings: (max - min) / (max -
    random level) of its setting means, the spread as a fraction of its best setting's gain
    over the random-action level; NaN where the best setting does not beat that level (or
    it is unmeasured).

    Why this zero: the old (max - min) / max was defined only for positive rewards
    (Acrobot-v1's are -1 per step) and changed when a constant was added to the reward.
    Measured from the random level, the range is the same under any shift and any positive
    scale of the reward, and 0.5 means half of what the best setting learned is lost at
    the worst.  With a random level of zero it is (max - min) / max.
    """
    means = means.dropna()
    if means.empty or not np.isfinite(random_level):
        return float("nan")
    best, worst = float(means.max()), float(means.min())
    if best <= random_level:
        return float("nan")
    return (best - worst) / (best - random_level)


def random_level(final: pd.DataFrame, condition: str) -> float:
    """Return a condition's random-action level over a sweep: the mean over its settings of
    its ``random_reward`` means (lsq.analysis.stats); NaN without them."""
    rows = final[(final["metric"] == "random_reward") & (final["condition"] == condition)]
    return float(rows["mean"].mean()) if len(rows) else float("nan")


def _range_text(name: str, value: float, best: float, level: float) -> str:
    if np.isfinite(value):
        return f"{name} {value:.2f}"
    if not np.isfinite(level):
        return f"{name} undefined (no random-action level measured)"
    return (
        f"{name} undefined (its best setting's final reward {best:.4g} does not beat its "
        f"random level {level:.4g})"
    )


def needs_no_tuning(claim: dict, evidence: dict[str, Evidence]) -> Verdict:
    """Judge 'target performs well without parameter tuning' on the sensitivity sweeps.

    Rule: over every swept setting (alpha x gamma, state bins), (a) the target's
    final_reward is never Holm-significantly below the baseline's at the same setting,
    (b) the target's relative range across settings is at most the baseline's, both
    defined (the relative range: (max - min) / (max - random level) of the setting means
    of final_reward, the random level the condition's mean random_reward over the sweep;
    undefined where the best setting does not beat the random level), and, where the claim
    names ``tuning_gain``, (c) the target gains no more from equal tuning than the baseline
    (tuned minus default learning_reward in the main experiment; the 95% CI of the
    target's gain minus the baseline's does not lie above zero). The gate: (b) and (c)
    give credit only where the target is not worse at most settings, that is, where in
    every sweep it is significantly worse than the baseline at fewer than half of the
    settings (being insensitive, or gaining little from tuning, is no merit in an agent
    that is worse almost everywhere). replicates: (a) and (b) in every sweep, and (c);
    partly replicates: (a) in every sweep, or (b) in every sweep or (c) with the gate open
    (worse at fewer than half of every sweep's settings); does not replicate: otherwise.
    Only sweeps where the baseline learns (gain over the random level, 95% CI above zero)
    at more than half of the settings count (a sweep without random-action episodes, whose
    gain is not measured, counts); with none, 'not testable: the baseline does not learn'
    (a sweep too short for learning says nothing about tuning).
    """
    target, baseline = claim["target"], claim["baseline"]
    rows, texts = [], []
    for name in claim["experiments"]:
        if name not in evidence or evidence[name].tests.empty:
            continue
        tests, final = evidence[name].tests, evidence[name].final
        pair = tests[
            (tests["metric"] == "final_reward")
            & (tests["target"] == target)
            & (tests["other"] == baseline)
        ]
        worse = int((pair["outcome"] == "target worse").sum())
        gains = final[(final["metric"] == GAIN) & (final["condition"] == baseline)]
        # no random episodes (no gain measured): the sweep counts, as before the gate
        learns_at = int((gains["ci_low"] > 0).sum()) if len(gains) else len(pair)
        means = final[final["metric"] == "final_reward"].pivot_table(
            index="problem", columns="condition", values="mean"
        )
        level = {c: random_level(final, c) for c in (target, baseline)}
        spread = {
            c: relative_range(means[c], level[c]) if c in means else float("nan")
            for c in (target, baseline)
        }
        defined = all(np.isfinite(v) for v in spread.values())
        rows.append(
            {
                "experiment": name,
                "settings": len(pair),
                "target_worse_at": worse,
                "target_better_at": int((pair["outcome"] == "target better").sum()),
                f"relative_range_{target}": spread[target],
                f"relative_range_{baseline}": spread[baseline],
                f"random_level_{target}": level[target],
                f"random_level_{baseline}": level[baseline],
                "a": worse == 0,
                "b": defined and spread[target] <= spread[baseline],
                "gate": worse < len(pair) / 2,
                "baseline_learns_at": learns_at,
                "informative": learns_at > len(pair) / 2,
            }
        )
        ranges = "; ".join(
            _range_text(c, spread[c], means[c].max() if c in means else np.nan, level[c])
            for c in (target, baseline)
        )
        texts.append(
            f"{name}: {target} significantly worse than {baseline} at {worse} of "
            f"{len(pair)} settings, better at {rows[-1]['target_better_at']}; relative range "
            f"of final reward (from the random level) {ranges}"
            + ("" if defined else ", so (b) gives no credit")
            + f"; {baseline} learns (gain over random, 95% CI above zero) at {learns_at} of "
            f"{len(pair)} settings"
            + ("" if rows[-1]["informative"] else ", too few: this sweep is not counted")
            + "."
        )
    if not rows:
        return Verdict(NOT_RUN, "No sensitivity sweep was found.", "—")
    details = pd.DataFrame(rows)
    if not details["informative"].any():
        return Verdict(
            NO_BASELINE_LEARNING,
            " ".join(texts) + f" In no sweep does {baseline} learn at more than half of the "
            "settings, so no sweep can show whether the target needs tuning.",
            _rule(needs_no_tuning),
            details.drop(columns=["a", "b", "gate", "informative"]),
        )
    counted = details[details["informative"]]
    a_all, b_all, gate = (bool(counted[k].all()) for k in ("a", "b", "gate"))
    gains = tuning_gains(claim, evidence)
    c = tuning_gain_condition(gains, target, baseline)
    c_holds = c is not None and c["holds"]
    if a_all and b_all and (c is None or c_holds):
        verdict = REPLICATES
    elif a_all or (gate and (b_all or c_holds)):
        verdict = PARTLY
    else:
        verdict = FAILS
    summary = " ".join(texts)
    if c is not None:
        summary += " " + c["text"]
    removed = [k for k, held in (("(b)", b_all), ("(c)", c_holds)) if held]
    if not gate and not a_all and removed:
        closed = counted[~counted["gate"]]
        summary += (
            f" The gate removes the credit of {' and '.join(removed)}: {target} is "
            "significantly worse than "
            f"{baseline} at "
            + ", ".join(
                f"{r.target_worse_at} of {r.settings} settings of {r.experiment}"
                for r in closed.itertuples()
            )
            + " (at least half), and being insensitive or gaining little from tuning is no "
            "merit in an agent that is worse at most settings."
        )
    details = details.drop(columns=["a", "b", "gate", "informative"])
    if c is not None:
        shown = gains.drop(columns=["tuned_values", "default_values"])
        details = pd.concat([details, shown], ignore_index=True)
    return Verdict(verdict, summary, _rule(needs_no_tuning), details)


def tuning_gains(claim: dict, evidence: dict[str, Evidence]) -> pd.DataFrame:
    """Return each agent's gain from tuning (claim 4's ``tuning_gain``): per pair default
    -> tuned condition of the named experiment, the tuned trials' mean of the metric minus
    the default's, its 95% bootstrap CI and a rank test (lsq.analysis.stats, paired or not as that
    experiment's analysis is).  Empty without the key or the per-trial summaries."""
    from lsq.analysis.stats import ANALYSES, compare, difference_ci

    spec = claim.get("tuning_gain")
    if not spec or spec.get("experiment") not in evidence:
        return pd.DataFrame()
    source = evidence[spec["experiment"]]
    metric = spec.get("metric", "learning_reward")
    trials = source.trials
    if trials.empty or metric not in trials:
        return pd.DataFrame()
    paired = ANALYSES[source.analysis].paired if source.analysis in ANALYSES else False
    rows = []
    for default, tuned in spec["pairs"].items():
        for problem, block in trials.groupby("problem", sort=False):
            wide = block.pivot_table(index="trial", columns="condition", values=metric)
            if default not in wide or tuned not in wide:
                continue
            both = wide[[tuned, default]].dropna() if paired else wide
            t = both[tuned].dropna().to_numpy(dtype=float)
            d = both[default].dropna().to_numpy(dtype=float)
            if len(t) == 0 or len(d) == 0:
                continue
            diff, low, high = difference_ci(t, d, paired)
            _, p = compare(t, d, paired)
            rows.append(
                {
                    "experiment": spec["experiment"],
                    "problem": problem,
                    "agent": default,
                    "tuned": tuned,
                    "metric": metric,
                    "gain": diff,
                    "ci_low": low,
                    "ci_high": high,
                    "p_value": p,
                    "n_tuned": len(t),
                    "n_default": len(d),
                    "tuned_values": t,
                    "default_values": d,
                }
            )
    return pd.DataFrame(rows)


def tuning_gain_condition(gains: pd.DataFrame, target: str, baseline: str) -> dict | None:
    """Return claim 4's condition (c) from the tuning gains, or None without both agents.

    (c) holds unless the target gains significantly more from tuning than the baseline:
    the 95% bootstrap CI of (target's gain) - (baseline's gain), the four groups resampled
    independently (or the two paired differences, for a paired analysis), lies above zero.
    """
    from lsq.analysis.stats import ALPHA, BOOTSTRAP_SAMPLES, BOOTSTRAP_SEED, resampling_weights

    if gains.empty:
        return None
    rows = {r["agent"]: r for _, r in gains.iterrows()}
    if target not in rows or baseline not in rows:
        return None
    t, b = rows[target], rows[baseline]
    groups = [t["tuned_values"], t["default_values"], b["tuned_values"], b["default_values"]]
    weights = resampling_weights(tuple(len(g) for g in groups), BOOTSTRAP_SAMPLES, BOOTSTRAP_SEED)
    means = [w @ g for w, g in zip(weights, groups, strict=True)]
    resampled = (means[0] - means[1]) - (means[2] - means[3])
    low, high = (float(x) for x in np.quantile(resampled, [ALPHA / 2, 1 - ALPHA / 2]))
    difference = float(t["gain"] - b["gain"])
    holds = not low > 0
    each = "; ".join(
        f"{r['agent']} {precision.with_ci(r['gain'], r['ci_low'], r['ci_high'], sign=True)} "
        f"(p = {precision.p_value(r['p_value'])})"
        for r in rows.values()
    )
    text = (
        f"Gain from equal tuning (tuned minus default condition, {t['metric']}, mean and 95% "
        f"CI, rank test p): {each}. {target}'s gain minus {baseline}'s: "
        f"{precision.with_ci(difference, low, high, sign=True)}, so {target} "
        + ("needs significantly more tuning." if not holds else "is not shown to need more tuning.")
    )
    return {"holds": holds, "difference": difference, "ci_low": low, "ci_high": high, "text": text}


def _rule(judge_function) -> str:
    return " ".join(judge_function.__doc__.split("Rule: ", 1)[1].split())


def against_each_baseline(judge_function):
    """Return a judge that applies ``judge_function`` to each of the claim's ``baselines``.

    Rule: the claim is judged against each baseline in turn; replicates if it replicates
    against every baseline, does not replicate if it does not replicate against any,
    partly replicates otherwise.
    """

    def judge_all(claim: dict, evidence: dict[str, Evidence]) -> Verdict:
        baselines = claim.get("baselines") or [claim["baseline"]]
        verdicts = {b: judge_function({**claim, "baseline": b}, evidence) for b in baselines}
        if len(verdicts) == 1:
            return next(iter(verdicts.values()))
        kinds = {v.verdict for v in verdicts.values()}
        if kinds == {REPLICATES}:
            overall = REPLICATES
        elif kinds <= {FAILS, NOT_RUN}:
            overall = FAILS if FAILS in kinds else NOT_RUN
        else:
            overall = PARTLY
        summary = " ".join(f"Against {b}: {v.verdict}. {v.summary}" for b, v in verdicts.items())
        rule = f"{_rule(judge_function)} {_rule(against_each_baseline)}"
        details = pd.concat(
            [v.details.assign(baseline=b) for b, v in verdicts.items()], ignore_index=True
        )
        return Verdict(overall, summary, rule, details)

    return judge_all


GAIN = "gain_over_random"


def learning_gains(claim: dict, evidence: dict[str, Evidence]) -> pd.DataFrame:
    """Return the ``gain_over_random`` rows (lsq.analysis.stats: per trial, the mean reward of the
    learning episodes minus that of the same trial's random-action episodes; mean and 95%
    bootstrap CI over trials) of every condition in the claim's experiments."""
    frames = [
        evidence[n].final.assign(experiment=n)
        for n in claim["experiments"]
        if n in evidence and not evidence[n].final.empty
    ]
    if not frames:
        return pd.DataFrame()
    finals = pd.concat(frames, ignore_index=True)
    return finals[finals["metric"] == GAIN].dropna(subset=["mean", "ci_low", "ci_high"])


def gain_text(gains: pd.DataFrame) -> str:
    """Return "Gain over the random level ...: a +x [lo, hi] (learns); ..." of ``gains``."""
    if gains.empty:
        return ""
    parts = []
    for row in gains.itertuples():
        where = "" if row.problem == "default" else f" on {row.problem}"
        state = "learns" if row.ci_low > 0 else "not shown to learn"
        parts.append(
            f"{row.condition}{where} "
            f"{precision.with_ci(row.mean, row.ci_low, row.ci_high, sign=True)} ({state})"
        )
    return (
        "Gain over the random level (mean reward per learning episode minus the same "
        "trials' random first episode, mean and 95% CI over trials): " + "; ".join(parts) + "."
    )


def only_if_the_target_learns(judge_function):
    """Return a judge that first asks whether the claim's target learns at all.

    Rule: judged only for a target that learns: its gain over the random level (per trial,
    mean reward of the learning episodes minus the same trial's random-action episodes)
    must have a 95% bootstrap CI above zero in every experiment and problem of the claim;
    otherwise, or where the gain was not measured, the verdict is 'not testable: the
    target does not learn'.
    """

    def judge_gated(claim: dict, evidence: dict[str, Evidence]) -> Verdict:
        gains = learning_gains(claim, evidence)
        target = gains[gains["condition"] == claim["target"]] if not gains.empty else gains
        shown = gain_text(gains)
        inner = judge_function(claim, evidence)
        if inner.verdict == NOT_RUN:
            return inner
        rule = f"{inner.rule} Gate: {_rule(only_if_the_target_learns)}"
        if target.empty:
            return Verdict(
                NOT_TESTABLE,
                f"Whether {claim['target']} learns was not measured (no random-action "
                "episodes, or no gain_over_random summary).",
                rule,
                learning=shown,
            )
        if not (target["ci_low"] > 0).all():
            return Verdict(
                NOT_TESTABLE,
                f"{claim['target']}'s reward while learning is not significantly above the "
                f"random-action level, so it cannot win or lose this claim. {shown}",
                rule,
                details=target.reset_index(drop=True),
                learning=shown,
            )
        summary = f"{inner.summary} {shown}" if shown else inner.summary
        return Verdict(inner.verdict, summary, rule, inner.details, learning=shown)

    return judge_gated


# How the forest plot's effects are standardised (effect_scale's second value).
BASELINE_SD = "baseline SD"
POOLED_SD = "pooled SD"
GAIN_SD = "SD of the gains"
NO_SD = "no spread"
RANDOM_LEVEL = "random level"  # lsq.analysis.summary's "other" of a gate row


def trial_sd(values: np.ndarray) -> float:
    """Return the between-trial standard deviation (ddof 1) of the finite ``values``; NaN
    with fewer than two."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return float(np.std(values, ddof=1)) if len(values) > 1 else float("nan")


def pooled_sd(a: np.ndarray, b: np.ndarray) -> float:
    """Return the pooled between-trial SD of two groups, sqrt(((n_a - 1) s_a^2 + (n_b - 1)
    s_b^2) / (n_a + n_b - 2)); NaN with fewer than three trials in all."""
    a, b = (np.asarray(x, dtype=float) for x in (a, b))
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    dof = len(a) + len(b) - 2
    if dof < 1:
        return float("nan")
    squares = sum(float(np.sum((x - x.mean()) ** 2)) for x in (a, b) if len(x))
    return float(np.sqrt(squares / dof))


def effect_scale(
    trials: pd.DataFrame, problem: str, metric: str, target: str, baseline: str
) -> tuple[float, str]:
    """Return (SD, which) that a decisive effect is divided by to standardise it.

    Read from the per-trial summaries (trials.csv): the baseline condition's between-trial
    SD of ``metric`` on ``problem`` (Glass's delta); where that is zero or undefined (every
    baseline trial equal, or one trial), the SD pooled over target and baseline; for a gate
    row (``baseline`` the random level: the target's gain over it) the SD of the target's
    per-trial gains.  (NaN, ``NO_SD``) where the chosen SD is zero or undefined too.  An SD
    no bigger than rounding (lsq.precision.ROUNDING of the values' size, at least 1: the
    rule by which a CI is printed as of zero width) counts as zero, so that a row printed
    "0 [0, 0]" is not drawn as an effect of noise over noise.
    """
    if trials.empty or metric not in trials:
        return float("nan"), NO_SD
    rows = trials[trials["problem"] == problem] if "problem" in trials else trials
    values = {c: block[metric].to_numpy(dtype=float) for c, block in rows.groupby("condition")}
    present = np.abs(rows[metric].to_numpy(dtype=float))
    present = present[np.isfinite(present)]
    floor = precision.ROUNDING * max(1.0, float(present.max()) if len(present) else 0.0)
    if baseline == RANDOM_LEVEL:
        sd = trial_sd(values.get(target, np.array([])))
        return (sd, GAIN_SD) if sd > floor else (float("nan"), NO_SD)
    base = values.get(baseline, np.array([]))
    sd = trial_sd(base)
    if sd > floor:
        return sd, BASELINE_SD
    sd = pooled_sd(values.get(target, np.array([])), base)
    return (sd, POOLED_SD) if sd > floor else (float("nan"), NO_SD)


def standardised(effects: pd.DataFrame, evidence: dict[str, Evidence]) -> pd.DataFrame:
    """Return ``effects`` (decisive rows: experiment, problem, metric, target, other,
    diff_mean, ci_low, ci_high) with ``scale_sd``, ``scale`` (which SD: ``effect_scale``)
    and ``std_diff``, ``std_low``, ``std_high``: the effect and its CI bounds divided by
    that SD (the SD taken as known: its own uncertainty is not in the interval)."""
    if effects.empty:
        return effects.assign(scale_sd=[], scale=[], std_diff=[], std_low=[], std_high=[])
    scales = [
        effect_scale(
            evidence[r["experiment"]].trials if r["experiment"] in evidence else pd.DataFrame(),
            r["problem"],
            r["metric"],
            r["target"],
            r["other"],
        )
        for _, r in effects.iterrows()
    ]
    sd = np.array([s for s, _ in scales], dtype=float)
    return effects.assign(
        scale_sd=sd,
        scale=[k for _, k in scales],
        std_diff=effects["diff_mean"].to_numpy(dtype=float) / sd,
        std_low=effects["ci_low"].to_numpy(dtype=float) / sd,
        std_high=effects["ci_high"].to_numpy(dtype=float) / sd,
    )


JUDGES: dict[str, Callable[[dict, dict[str, Evidence]], Verdict]] = {
    "not_run": not_run,
    "bandit_target_vs_baseline": bandit_target_vs_baseline,
    "learns_faster": only_if_the_target_learns(against_each_baseline(learns_faster)),
    "avoids_stagnant_loops": only_if_the_target_learns(
        against_each_baseline(avoids_stagnant_loops)
    ),
    "needs_no_tuning": needs_no_tuning,
}
# Old judge name -> its new one (a config naming the old one is refused with the new).
RENAMED_JUDGES = {
    "swing_learns_faster": "learns_faster",
    "swing_avoids_stagnant_loops": "avoids_stagnant_loops",
    "swing_needs_no_tuning": "needs_no_tuning",
}


def on_problem(claim: dict, evidence: dict[str, Evidence]) -> dict[str, Evidence]:
    """Return ``evidence`` with the claim's experiments cut down to its ``problem`` (a claim
    key: the one problem of its experiments that it is judged on; all of them without it).
    """
    problem = claim.get("problem")
    if problem is None:
        return evidence

    def rows(frame: pd.DataFrame) -> pd.DataFrame:
        if "problem" not in frame:
            return frame
        return frame[frame["problem"] == problem].reset_index(drop=True)

    cut = dict(evidence)
    for name in claim.get("experiments", []):
        if name in evidence:
            e = evidence[name]
            cut[name] = replace(
                e, tests=rows(e.tests), final=rows(e.final), curves=rows(e.curves),
                trials=rows(e.trials),
            )  # fmt: skip
    return cut


def judge(claim: dict, evidence: dict[str, Evidence]) -> Verdict:
    """Return the verdict of ``claim`` by its named judge (on its ``problem``, if it names
    one: ``on_problem``)."""
    name = claim.get("judge", "not_run")
    if renamed := registry.renamed("judge", name, RENAMED_JUDGES):
        raise ValueError(renamed)
    if name not in JUDGES:
        raise ValueError(f"claim judge {name!r} is not one of {sorted(JUDGES)}")
    evidence = on_problem(claim, evidence)
    verdict = JUDGES[name](claim, evidence)
    verdict.robustness = robustness(claim, evidence, verdict)
    return verdict


def robustness(claim: dict, evidence: dict[str, Evidence], verdict: Verdict) -> dict | str | None:
    """Return how robust the claim's verdict is over its specifications (Verdict.robustness).

    Claims 2 and 3 (``robustness: <experiment with a robustness block>``): the
    specifications of lsq.analysis.robustness, each deciding the claim by
    ``lsq.analysis.robustness.RULES``; claim 1 (``robustness: <a bandit_grid experiment>``): the
    grid's two-armed problems, holding where the target's final regret is Holm-significantly
    lower than the baseline's and failing where higher; claim 4: no specifications of its
    own (it is a statement about the spread over settings), said in a sentence.
    """
    from lsq.analysis import robustness as study

    if verdict.verdict == NOT_RUN:
        return None
    judge_name = claim.get("judge")
    if judge_name == "needs_no_tuning":
        details = verdict.details
        if details.empty or "settings" not in details:
            return None
        sweeps = details.dropna(subset=["settings"])
        return (
            "no specifications of its own (it is about the spread over its sweeps' "
            f"{int(sweeps['settings'].sum())} settings); at them {claim['target']} is "
            f"significantly better at {int(sweeps['target_better_at'].sum())}, worse at "
            f"{int(sweeps['target_worse_at'].sum())}"
        )
    source = claim.get("robustness")
    if source is None:
        return None
    if source not in evidence:
        return f"robustness study {source} not in this run"
    found = evidence[source]
    if found.analysis == "bandit_grid":
        tests = found.tests
        if tests.empty:
            return None
        rows = tests[
            (tests["target"] == claim["target"])
            & (tests["other"] == claim.get("baseline"))
            & (tests["metric"] == "regret")
        ]
        outcome = rows["outcome"]
        return {
            "holds": int((outcome == "target better").sum()),
            "specifications": len(rows),
            "fails": int((outcome == "target worse").sum()),
            "rule": "the two-armed problems of " + source + ": holds where the final regret is "
            "Holm-significantly lower than the baseline's, fails where higher",
            "table": rows[["problem", "diff_mean", "ci_low", "ci_high", "p_holm", "outcome"]],
        }
    counts = study.claim_counts(found.robustness, judge_name)
    return counts if counts is not None else f"robustness study {source} has no rows"


# Below this every number of the learnability text is printed in scientific notation: a
# reward that never leaves 1e-11 is not "0 [0, 0]" (lsq.precision rounds to 1 as its unit).
TINY = 1e-6


def learnability(spec: dict, final: pd.DataFrame) -> dict | None:
    """Return a task's learnability criterion judged from its experiment's ``final``
    table (``spec``: the experiment's ``learnable`` entry), or None without one.

    The criterion, declared in the config before any agent is compared: the condition
    ``spec["agent"]`` (tuned epsilon-greedy Q-learning) learns, meaning its learning gain
    over the random first episode (``gain_over_random``, per trial) has a 95% CI above
    zero; with ``success_last_10``, also its mean success rate over the last 10 episodes
    reaches that fraction.  ``random_reward`` is the random-action level.
    """
    if not spec:
        return None
    agent = spec["agent"]
    rows = final[final["condition"] == agent].set_index("metric") if len(final) else final
    needed = ["gain_over_random", "random_reward", "learning_reward"]
    threshold = spec.get("success_last_10")
    if threshold is not None:
        needed.append("success_last_10")
    missing = [m for m in needed if m not in getattr(rows, "index", [])]
    if missing:
        return {"agent": agent, "passed": None, "text": f"not measured ({', '.join(missing)})"}

    def number(metric: str) -> str:
        row = rows.loc[metric]
        values = (row["mean"], row["ci_low"], row["ci_high"])
        if 0 < max(abs(v) for v in values) < TINY:  # dm_control's acrobot: rewards ~1e-13
            return "{:.2g} [{:.2g}, {:.2g}]".format(*values)
        return precision.with_ci(*values)

    gain = rows.loc["gain_over_random"]
    learns = bool(gain["ci_low"] > 0)
    parts = [
        f"random-action level (the first episode) {number('random_reward')}",
        f"learning reward {number('learning_reward')}",
        f"gain over random {number('gain_over_random')} "
        f"({'CI above zero' if learns else 'CI not above zero'})",
    ]
    passed = learns
    if threshold is not None:
        success = rows.loc["success_last_10"]
        reached = bool(success["mean"] >= threshold)
        passed &= reached
        parts.append(
            f"success over the last 10 episodes {number('success_last_10')} "
            f"({'at least' if reached else 'below'} {threshold:g})"
        )
    trials = int(gain["n"])
    return {
        "agent": agent,
        "trials": trials,
        "passed": passed,
        "text": f"{agent}, {trials} trials: " + "; ".join(parts) + ".",
    }
