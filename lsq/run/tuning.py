"""Equal tuning: pick each agent's configuration from a tuning experiment, by a rule
declared in config.yaml before anything runs.

A tuning experiment (``tuning:`` in config.yaml) gives every group (an agent) the same
number of candidate configurations; each candidate is a condition ``<group>.<candidate>``
run on the experiment's own seed, which no evaluation experiment shares (checked by
:class:`lsq.run.plan.Plan`).  The rule, ``tuning.select.metric``, names one per-trial summary
of the experiment's analysis (``lsq.analysis.stats``); the selected candidate of a group is the one
with the best mean of that summary over its tuning trials (all problems pooled), higher or
lower as the summary says (``Summary.lower_is_better``); a tie goes to the candidate listed
first in config.yaml.  Conditions of other experiments written ``{tuned: <experiment>,
group: <group>}`` then run the selected candidate's overrides.

    python -m lsq.run.tuning --trials results/stats/swing_tuning/trials.csv \
        --spec '{"analysis": "swing", "metric": "learning_reward", "groups": {...}}' \
        --output results/tuning/swing_tuning.yaml
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from lsq import io
from lsq.analysis.stats import analyses, bootstrap_mean_ci


def lower_is_better(analysis: str, metric: str) -> bool:
    """Return whether a smaller value of ``metric`` is better (its Summary's direction)."""
    for summary in analyses()[analysis].summaries:
        if summary.name == metric:
            return summary.lower_is_better
    raise KeyError(f"{metric!r} is not a summary of analysis {analysis!r}")


def select(
    trials: pd.DataFrame, groups: dict[str, dict[str, list[str]]], metric: str, lower: bool
) -> dict:
    """Return the selection: per group, every candidate's mean (CI, n) and the chosen one.

    ``trials``: per-trial summaries (``trials.csv``); ``groups``: group -> {condition:
    overrides}, in config order.  Raises ValueError naming a candidate without trials.
    """
    if metric not in trials.columns:
        raise ValueError(f"trials have no column {metric!r} (columns: {list(trials.columns)})")
    out = {}
    for group, candidates in groups.items():
        rows = []
        for condition, overrides in candidates.items():
            values = trials.loc[trials["condition"] == condition, metric].to_numpy(dtype=float)
            values = values[~np.isnan(values)]
            if len(values) == 0:
                raise ValueError(f"tuning candidate {condition!r} has no trials with {metric!r}")
            mean, low, high = bootstrap_mean_ci(values)
            rows.append(
                {
                    "condition": condition,
                    "overrides": list(overrides),
                    "mean": float(mean[0]),
                    "ci_low": float(low[0]),
                    "ci_high": float(high[0]),
                    "n": len(values),
                }
            )
        means = np.array([r["mean"] for r in rows])
        best = int(np.argmin(means) if lower else np.argmax(means))  # first of ties
        out[group] = {
            "selected": rows[best]["condition"],
            "overrides": list(rows[best]["overrides"]),  # a copy: no YAML alias
            "candidates": rows,
        }
    return out


def read_selection(path: str | Path) -> dict[str, list[str]]:
    """Return group -> the selected candidate's overrides, from a selection file."""
    data = yaml.safe_load(Path(path).read_text())
    return {group: list(entry["overrides"]) for group, entry in data["groups"].items()}


def main(argv: list[str] | None = None) -> None:
    """Command line: write the selection of one tuning experiment."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", required=True, help="the experiment's trials.csv")
    parser.add_argument("--spec", required=True, help="JSON: experiment, analysis, metric, groups")
    parser.add_argument("--output", required=True)
    args = parser.parse_args(argv)
    spec = json.loads(args.spec)
    try:
        lower = lower_is_better(spec["analysis"], spec["metric"])
        groups = select(pd.read_csv(args.trials), spec["groups"], spec["metric"], lower)
    except (KeyError, ValueError) as error:
        print(f"lsq.run.tuning: {error}", file=sys.stderr)
        sys.exit(2)
    document = {
        "experiment": spec["experiment"],
        "rule": {
            "metric": spec["metric"],
            "statistic": "mean over the tuning trials",
            "better": "lower" if lower else "higher",
            "ties": "the candidate listed first",
        },
        "groups": groups,
    }
    io.write_text(args.output, yaml.safe_dump(document, sort_keys=False))
    for group, entry in groups.items():
        print(f"{group}: {entry['selected']} of {len(entry['candidates'])}")


if __name__ == "__main__":
    main()
