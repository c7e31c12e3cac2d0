"""What the report says first about each claim: its decisive effects and one headline.

A claim's *decisive effects* are the comparisons its judge's rule turns on (lsq.analysis.claims):
the rows of the claim's experiments' ``tests.csv`` for its target against its baselines,
on the metrics named in ``DECISIVE`` for its judge.  The headline is one sentence with
those effects and their 95% CIs, rounded to the precision the CIs support
(:mod:`lsq.precision`); the forest plot draws the same rows.  Everything is read from the
statistics; a judge not listed here gets a headline from its own summary and no row.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import pandas as pd

from lsq import precision
from lsq.analysis import claims

# judge -> the metrics its rule decides on, in the order the headline gives them.
DECISIVE = {
    "bandit_target_vs_baseline": ("regret",),
    "learns_faster": ("learning_reward",),
    "avoids_stagnant_loops": ("greedy_stagnant", "stagnant_fraction"),
    "needs_no_tuning": ("final_reward",),
}
# How the headline and the forest plot name a metric.
METRIC_NAMES = {
    "regret": "final regret",
    "learning_reward": "reward per episode over learning",
    "final_reward": "final reward",
    "stagnant_fraction": "fraction of episodes stuck in a loop",
    "greedy_stagnant": "fraction of trials stuck under the greedy policy",
}
# Shorter, for the forest plot's labels.
SHORT_NAMES = {
    "regret": "final regret",
    "learning_reward": "learning reward",
    "final_reward": "final reward",
    "stagnant_fraction": "stuck, learning",
    "greedy_stagnant": "stuck, greedy",
    "gain_over_random": "gain over random",
}


@dataclass
class ClaimSummary:
    """The decisive rows of one claim (tests.csv columns plus experiment, arms, label) and
    its headline sentence."""

    effects: pd.DataFrame
    headline: str
    evidence: pd.DataFrame  # every compared row the rule reads (for the evidence table)
    short: str = ""  # the summary table's headline; "" for short_headline(headline)

    def __post_init__(self) -> None:
        self.short = self.short or short_headline(self.headline)


def baselines_of(claim: dict) -> list[str]:
    """Return the claim's baselines (``baselines`` or the one ``baseline``)."""
    return list(claim.get("baselines") or ([claim["baseline"]] if claim.get("baseline") else []))


def compared_rows(
    claim: dict, evidence: dict[str, claims.Evidence], metrics: tuple[str, ...]
) -> pd.DataFrame:
    """Return the tests.csv rows of the claim's target against its baselines on ``metrics``."""
    frames = []
    for name in claim.get("experiments", []):
        if name not in evidence or evidence[name].tests.empty:
            continue
        tests = evidence[name].tests
        rows = tests[
            (tests["target"] == claim.get("target"))
            & tests["other"].isin(baselines_of(claim))
            & tests["metric"].isin(metrics)
        ].assign(experiment=name)
        rows["arms"] = rows["problem"].map(evidence[name].arms)
        frames.append(rows)
    if not frames:
        return pd.DataFrame()
    out = pd.concat(frames, ignore_index=True)
    order = {
        "metric": {m: i for i, m in enumerate(metrics)},
        "other": {b: i for i, b in enumerate(baselines_of(claim))},
    }
    return out.sort_values(
        ["other", "metric", "experiment", "problem"],
        key=lambda c: c.map(order[c.name]) if c.name in order else c,
        kind="stable",
    ).reset_index(drop=True)


def oriented(row: pd.Series) -> tuple[float, float, float]:
    """Return (effect, low, high) with the sign that makes positive favour the target."""
    sign = -1.0 if bool(row["lower_is_better"]) else 1.0
    low, high = sorted((sign * row["ci_low"], sign * row["ci_high"]))
    return sign * row["diff_mean"], low, high


def effect_text(row: pd.Series) -> str:
    """Return "target − other = d [lo, hi]" with the CI's precision."""
    return (
        f"{row['target']} − {row['other']} = "
        f"{precision.with_ci(row['diff_mean'], row['ci_low'], row['ci_high'])}"
    )


def _bandit(claim: dict, rows: pd.DataFrame, drawn: set[str]) -> tuple[pd.DataFrame, str]:
    """Claim 1: the count of wins and losses over the two-armed problems, and the effect on
    problems drawn at random (averaged over problems) or, without one, the median problem."""
    two = rows[rows["arms"] == 2]
    if two.empty:
        return two, ""
    wins = int((two["outcome"] == "target better").sum())
    losses = int((two["outcome"] == "target worse").sum())
    random = two[two["problem"].isin(drawn)]
    if not random.empty:
        decisive, where = random.iloc[:1], "drawn at random"
        said = "on two-armed problems drawn at random"
    else:
        ranked = two.sort_values("diff_mean", kind="stable").reset_index(drop=True)
        decisive = ranked.iloc[[(len(ranked) - 1) // 2]]
        where = f"median problem {decisive['problem'].iloc[0]}"
        said = f"on the median problem, {decisive['problem'].iloc[0]}"
    row = decisive.iloc[0]
    text = (
        f"Final regret, {claim['target']} against {row['other']}: significantly lower on "
        f"{wins} of {len(two)} two-armed problems, higher on {losses}; {said}, "
        f"{effect_text(row)} (Holm p {_p(row['p_holm'])})."
    )
    return decisive.assign(where=where), text


def _p(p: float) -> str:
    text = precision.p_value(p)
    return text if text.startswith("<") else f"= {text}"


def _per_baseline(rows: pd.DataFrame) -> pd.DataFrame:
    """One decisive row per (baseline, metric) present, the metrics in the rule's order."""
    return rows.groupby(["other", "metric"], sort=False).head(1)


def _no_tuning(claim: dict, rows: pd.DataFrame) -> tuple[pd.DataFrame, str]:
    """Claim 4: per sweep, the setting where the target does worst against the baseline."""
    picked, parts = [], []
    for name, block in rows.groupby("experiment", sort=False):
        effect = block.apply(lambda r: oriented(r)[0], axis=1)
        worst = block.loc[[effect.idxmin()]]
        row = worst.iloc[0]
        worse = int((block["outcome"] == "target worse").sum())
        parts.append(
            f"{name}: significantly worse at {worse} of {len(block)} settings; at its worst, "
            f"{row['problem']}, {effect_text(row)}"
        )
        picked.append(worst.assign(where=f"worst setting: {row['problem']}"))
    text = f"{METRIC_NAMES['final_reward'].capitalize()}, {claim['target']} against " + (
        f"{baselines_of(claim)[0]}: " + "; ".join(parts) + "."
    )
    return pd.concat(picked, ignore_index=True), text


def summarise(
    claim: dict,
    verdict: claims.Verdict,
    evidence: dict[str, claims.Evidence],
    drawn: set[str] = frozenset(),
) -> ClaimSummary:
    """Return the claim's decisive effects and headline (``drawn``: the problems whose arm
    probabilities are drawn at random per run)."""
    judge = claim.get("judge", "not_run")
    metrics = DECISIVE.get(judge)
    gate = _gate(claim, verdict)
    if gate is not None:
        return gate
    if verdict.verdict == claims.NOT_RUN or metrics is None:
        return ClaimSummary(pd.DataFrame(), first_sentence(verdict.summary), pd.DataFrame())
    rows = compared_rows(claim, evidence, metrics)
    if rows.empty:
        return ClaimSummary(pd.DataFrame(), first_sentence(verdict.summary), rows)
    if judge == "bandit_target_vs_baseline":
        effects, text = _bandit(claim, rows, set(drawn))
        rows = rows[rows["arms"] == 2]
    elif judge == "needs_no_tuning":
        effects, text = _no_tuning(claim, rows)
    else:
        effects = _per_baseline(rows).assign(where="")
        parts = []
        for metric, block in effects.groupby("metric", sort=False):
            each = "; ".join(
                f"{effect_text(r)} (Holm p {_p(r['p_holm'])})" for _, r in block.iterrows()
            )
            parts.append(f"{METRIC_NAMES.get(metric, metric).capitalize()}: {each}")
        text = ". ".join(parts) + "."
    effects = effects.assign(label=[label(claim, r) for _, r in effects.iterrows()])
    return ClaimSummary(effects.reset_index(drop=True), text, rows)


GAIN = "gain_over_random"


def _gate(claim: dict, verdict: claims.Verdict) -> ClaimSummary | None:
    """A claim the target cannot win because it does not learn (lsq.analysis.claims' gate): its
    decisive effect is the target's gain over the random level, which is not above zero."""
    if not verdict.verdict.startswith("not testable"):
        return None
    details = verdict.details
    if details.empty or "metric" not in details or not (details["metric"] == GAIN).any():
        return ClaimSummary(pd.DataFrame(), first_sentence(verdict.summary), pd.DataFrame())
    rows = details[details["metric"] == GAIN].assign(
        target=claim["target"],
        other=claims.RANDOM_LEVEL,
        diff_mean=lambda d: d["mean"],
        lower_is_better=False,
        p_holm=float("nan"),
        outcome=lambda d: [
            "target better" if low > 0 else "no significant difference" for low in d["ci_low"]
        ],
        where="gate: does the target learn?",
    )
    if "experiment" not in rows:
        rows = rows.assign(experiment=claim["experiments"][0])
    parts = [
        f"{precision.with_ci(r['mean'], r['ci_low'], r['ci_high'])}"
        + ("" if r["problem"] == "default" else f" on {r['problem']}")
        for _, r in rows.iterrows()
    ]
    text = (
        f"{claim['target']} is not shown to learn: its gain over the random level is "
        f"{'; '.join(parts)}. The gain is its mean reward per episode while learning minus its "
        "random first episode; not above zero, the comparisons with the baselines decide "
        "nothing."
    )
    short = f"{claim['target']} not shown to learn: gain over random {'; '.join(parts)}"
    rows = rows.assign(label=[label(claim, r) for _, r in rows.iterrows()])
    return ClaimSummary(rows.reset_index(drop=True), text, pd.DataFrame(), short)


# How the forest plot's group labels name a claim: its target and what its judge tests.
CLAIM_TITLES = {
    "bandit_target_vs_baseline": "{target} beats {baseline} on two-armed bandits",
    "learns_faster": "{target} learns faster",
    "avoids_stagnant_loops": "{target} avoids stagnant loops",
    "needs_no_tuning": "{target} needs no tuning",
}


def claim_title(claim_id: str, claim: dict) -> str:
    """Return a claim's short title (``CLAIM_TITLES`` of its judge; else its id)."""
    title = CLAIM_TITLES.get(claim.get("judge", ""))
    baselines = baselines_of(claim)
    if title is None or "target" not in claim:
        return claim_id
    return title.format(target=claim["target"], baseline=", ".join(baselines))


def forest_label(row: pd.Series) -> str:
    """Return a forest plot row's label: the metric and the baseline (the group label
    names the claim and its target), where it was measured if the rule picked a problem."""
    name = SHORT_NAMES.get(row["metric"], row["metric"])
    if row["other"] == claims.RANDOM_LEVEL:
        return f"gate: {row['target']}'s {name}"
    where = f", {row['where']}" if row.get("where") else ""
    return f"{name} vs {row['other']}{where}"


def label(claim: dict, row: pd.Series) -> str:
    """Return the forest plot's label of a decisive row."""
    where = f"\n{row['where']}" if row.get("where") else ""
    name = SHORT_NAMES.get(row["metric"], row["metric"])
    return f"{name}, {row['target']} vs {row['other']}{where}"


def short_headline(headline: str) -> str:
    """Return the headline for the summary table: its first sentence (the rule's first
    measure) without the Holm p-values, which the claim's section gives."""
    return re.sub(r"\s\(Holm p [^)]*\)", "", first_sentence(headline))


def short_statement(statement: str) -> str:
    """Return a claim's statement for the summary table: its first sentence without the
    parenthesis that ends it (what is measured, a source), which the claim's section gives."""
    return re.sub(r"\s*\([^()]*\)(?=[.!?]?$)", "", first_sentence(statement))


def first_sentence(text: str) -> str:
    """Return the first sentence of ``text``."""
    return re.split(r"(?<=[.!?])\s+", text.strip(), maxsplit=1)[0] if text else ""


def rule_gist(rule: str) -> str:
    """Return a judge's rule in two sentences: what it measures, and how that decides
    (the first sentence and the one giving the verdicts' conditions, 'replicates: ...')."""
    sentences = re.split(r"(?<=\.)\s+", rule.strip())
    if not sentences or rule.strip() in ("", "—"):
        return rule
    first = sentences[0]
    decides = next((s for s in sentences[1:] if s.lower().startswith("replicates:")), None)
    gist = [first] + ([decides] if decides and decides != first else sentences[1:2])
    gate = next((s for s in sentences if s.startswith("Gate:")), None)
    if gate:  # lsq.analysis.claims' gate decides before the rule does
        gist.append(gate)
    return " ".join(s[0].upper() + s[1:] for s in gist)


# The causes of a robustness study's counts (lsq.analysis.robustness.claim_counts), as the lines
# name them after holds: (key, phrase, shown at 0: the fails are named even when none).
CAUSES = (
    ("fails", "fails in {}", True),
    ("no_effect", "no difference of the declared size in {}", False),
    ("inconclusive", "inconclusive in {}", False),
    ("reading_still", "the reading does not learn in {}", False),
    # the old key of the same cause, in counts made by hand (claim 1's grid has none)
    ("not_testable", "not testable in {} (the variant does not learn)", False),
)


def causes_text(counts: dict) -> str:
    """Return ", fails in m, inconclusive in i, ..." of ``counts`` (key -> number): each
    cause of ``CAUSES`` it has, the fails even at 0, the others where there are some."""
    return "".join(
        ", " + phrase.format(counts[key])
        for key, phrase, at_zero in CAUSES
        if counts.get(key) is not None and (counts[key] or at_zero)
    )


def robustness_text(verdict: claims.Verdict, *, short: bool = False) -> str:
    """Return "holds in k of n specifications, fails in m, ..." when the verdict carries the
    robustness study's counts (``verdict.robustness``: a mapping with ``holds``,
    ``specifications`` and the causes of lsq.analysis.robustness.claim_counts, or a sentence),
    else "" (``short``: for the summary table, "k/n hold, m fail" of the specifications, the
    fails left out at 0).  Negative controls (no tuned baseline learns) are named apart:
    they are not among the n."""
    robust = getattr(verdict, "robustness", None)
    if not robust:
        return ""
    if isinstance(robust, str):
        return "" if short else robust
    holds, total = robust.get("holds"), robust.get("specifications", robust.get("n"))
    if holds is None or total is None:
        return ""
    controls = robust.get("baseline_still") or 0
    if short:  # one line beside the verdict: the causes are in the claim's section
        text = f"{holds}/{total} hold" + (
            f", {robust['fails']} fail" if robust.get("fails") else ""
        )
        return text + (f"; {controls} controls" if controls else "")
    text = f"holds in {holds} of {total} specifications" + causes_text(robust)
    if controls:
        names = ", ".join(robust.get("controls") or [])
        text += (
            f"; {controls} more on negative controls, where no tuned baseline learns "
            f"({names}): not counted"
        )
    if robust.get("flips"):
        flips = robust["flips"]
        text += (
            f"; the verdict flips with the reading: it holds with {', '.join(flips['holds'])} "
            f"and fails with {', '.join(flips['fails'])}"
        )
    if robust.get("trials") and np.isfinite(robust.get("power", np.nan)):
        text += (
            f"; at {robust['trials']} paired trials each counted test has power "
            f"{robust['power']:.2f} to detect a standardised effect of "
            f"{robust.get('effect', 0.8):g} after Holm"
        )
        if np.isfinite(robust.get("inconclusive_chance", np.nan)):
            text += (
                f", and at most a {robust['inconclusive_chance']:.2f} chance of ending "
                "inconclusive whatever the true effect"
            )
    return text


def fragile_text(task: str, robust: dict | str | None) -> str:
    """Return "on <task> the verdict flips with the reading: it holds with ..., fails with
    ..." when some readings hold and others fail there (lsq.analysis.robustness.flips), else ""."""
    if not isinstance(robust, dict) or not robust.get("flips"):
        return ""
    flips = robust["flips"]
    return (
        f"on {task} the verdict flips with the reading: it holds with "
        f"{', '.join(flips['holds'])} and fails with {', '.join(flips['fails'])}"
    )


def family_robustness(members: list[tuple[str, dict | str | None]], *, short: bool = False) -> str:
    """Return a claim family's robustness line over its tasks (``members``: (task, the
    verdict's robustness) per claim of the family): "holds in k of n specifications over
    the t tasks (giant swing a of b, ...), fails in m", then each fragile task's flip, or
    "" where fewer than two tasks have a study (``short``: for the summary table, "k of n
    specifications hold over the t tasks")."""
    counted = [(task, r) for task, r in members if isinstance(r, dict) and "holds" in r]
    if len(counted) < 2:
        return ""
    total = {k: sum(int(r.get(k) or 0) for _, r in counted) for k in ("holds", "specifications")}
    if short:
        return (
            f"{total['holds']} of {total['specifications']} specifications hold over the "
            f"{len(counted)} tasks"
        )
    per_task = ", ".join(f"{task} {r['holds']} of {r['specifications']}" for task, r in counted)
    text = (
        f"holds in {total['holds']} of {total['specifications']} specifications over the "
        f"{len(counted)} tasks ({per_task})"
    )
    text += causes_text(
        {key: sum(int(r.get(key) or 0) for _, r in counted) for key, _, _ in CAUSES}
    )
    fragile = [fragile_text(task, r) for task, r in counted]
    fragile = [f for f in fragile if f]
    return text + ("; " + "; ".join(fragile) if fragile else "")


def family_tally(verdicts: list[str], *, short: bool = False) -> str:
    """Return the line of a claim family (the same claim on several tasks, lsq.analysis.claims
    .families): "holds on k of n tasks, partly on p, fails on f" from its verdicts, one per
    task.  A task whose target does not learn (the gate's 'not testable') is not counted
    as failing: the count is then over the learnable tasks, and the line says how many
    were not testable; a task not run yet is said apart the same way (``short``: for the
    summary table, whose rows show why a task is not testable, without the reason)."""
    n = len(verdicts)
    count = {
        kind: sum(v == kind for v in verdicts)
        for kind in (claims.REPLICATES, claims.PARTLY, claims.FAILS, claims.NOT_RUN)
    }
    untestable = sum(v.startswith("not testable") for v in verdicts)
    judged = n - untestable - count[claims.NOT_RUN]
    apart = [
        f"not testable on {untestable}" + ("" if short else " (the target does not learn)")
        if untestable
        else "",
        f"not run yet on {count[claims.NOT_RUN]}" if count[claims.NOT_RUN] else "",
    ]
    apart = [a for a in apart if a]
    if judged == 0:
        return f"judged on none of its {n} tasks: " + ", ".join(apart)
    if judged == n:
        over = f"{n} tasks"
    elif untestable and not count[claims.NOT_RUN]:
        over = f"the {judged} learnable task{'s' if judged > 1 else ''}"
    else:
        over = f"the {judged} task{'s' if judged > 1 else ''} judged"
    text = f"holds on {count[claims.REPLICATES]} of {over}"
    for kind, word in ((claims.PARTLY, "partly"), (claims.FAILS, "fails")):
        if count[kind]:
            text += f", {word} on {count[kind]}"
    return "; ".join([text, *apart])
