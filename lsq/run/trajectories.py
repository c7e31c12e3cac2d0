"""Re-simulate chosen trials of a giant-swing experiment and record their motion.

    python -m lsq.run.trajectories --table results/tables/swing.parquet \
        --conditions results/tables/swing.conditions.yaml \
        --trials results/stats/swing/trials.csv --condition ls_q \
        --output results/trajectories/swing/ls_q.parquet

A trial's numbers depend only on its config and seed (:mod:`lsq.seeding`), so running
it again alone reproduces it exactly; this module checks that (the re-run's episode
rewards must equal the table's) and records the last episode step by step.  Chosen
per condition: the typical trial (median final reward) and the most stagnant trial.
The pipeline runs one job per condition (``--condition``), so the re-simulations, which
come last in the DAG, share the cores.
"""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd
import yaml

from lsq import io, seeding
from lsq.analysis.stats import typical_trials
from lsq.run.config import compose, to_trial
from lsq.td import learn


class ReproductionError(RuntimeError):
    """A re-simulated trial did not reproduce the results table."""


def choose(per_trial: pd.DataFrame) -> pd.DataFrame:
    """Return (condition, trial, role) rows: each condition's typical and most stagnant trial."""
    rows = [
        {"condition": c, "trial": t, "role": "typical"}
        for c, t in typical_trials(per_trial).items()
    ]
    for condition, group in per_trial.groupby("condition", sort=False):
        ranked = group.sort_values(["stagnant_fraction", "trial"], ascending=[False, True])
        rows.append(
            {"condition": condition, "trial": int(ranked.iloc[0]["trial"]), "role": "most_stagnant"}
        )
    return pd.DataFrame(rows)


def resimulate(cfg: dict, trials: list[int], expected: pd.DataFrame) -> pd.DataFrame:
    """Return the last episode's trajectories of ``trials`` (one chunk, in lockstep).

    Raise ReproductionError unless every episode's reward equals ``expected``'s.
    """
    overrides = [f"task={cfg['task']['name']}", f"agent={cfg['agent']['name']}"]
    overrides += [f"task.{k}={_value(v)}" for k, v in cfg["task"].items() if k != "name"]
    overrides += [f"agent.{k}={_value(v)}" for k, v in cfg["agent"].items() if k != "name"]
    trial_cfg = to_trial(compose([*overrides, f"seed={cfg['seed']}"]))
    last = trial_cfg.task.episodes - 1
    seeds = [seeding.trial_seed(cfg["seed"], t) for t in trials]
    result = learn.simulate(
        trial_cfg.task,
        trial_cfg.agent,
        seeds,
        trials,
        record_trials=trials,
        record_episodes=[last],
    )
    again = result.episodes.sort_values(["trial", "episode"])["reward"].to_numpy()
    recorded = expected.sort_values(["trial", "episode"])["reward"].to_numpy()
    if not np.array_equal(again, recorded):
        raise ReproductionError(f"trials {trials} did not reproduce their recorded rewards")
    return result.trajectories


def _value(value) -> str:
    from lsq.run.plan import format_value

    return "null" if value is None else format_value(value)


def main(argv: list[str] | None = None) -> None:
    """Command line: record the chosen trials' motion."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", required=True)
    parser.add_argument("--conditions", required=True)
    parser.add_argument("--trials", required=True)
    parser.add_argument("--condition", help="only this condition (default: every one)")
    parser.add_argument("--output", required=True)
    args = parser.parse_args(argv)
    table = io.read_table(args.table)
    with open(args.conditions) as handle:
        configs = yaml.safe_load(handle)
    per_trial = pd.read_csv(args.trials)
    problem = per_trial["problem"].iloc[0]
    per_trial = per_trial[per_trial["problem"] == problem]
    if args.condition is not None:
        known = list(dict.fromkeys(per_trial["condition"]))
        if args.condition not in known:
            parser.error(f"--condition {args.condition!r} is not in {args.trials}: {known}")
        per_trial = per_trial[per_trial["condition"] == args.condition]
    frames = []
    chosen = choose(per_trial)
    for condition, roles in chosen.groupby("condition", sort=False):
        trials = sorted(set(roles["trial"]))
        expected = table[
            (table["problem"] == problem)
            & (table["condition"] == condition)
            & table["trial"].isin(trials)
        ]
        trajectories = resimulate(configs[problem][condition], trials, expected)
        for row in roles.itertuples():
            frames.append(
                trajectories[trajectories["trial"] == row.trial].assign(
                    problem=problem, condition=condition, role=row.role
                )
            )
    io.write_table(args.output, pd.concat(frames, ignore_index=True))
    print(f"{len(frames)} trajectories -> {args.output}")


if __name__ == "__main__":
    main()
