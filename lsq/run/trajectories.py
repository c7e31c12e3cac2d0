"""The chosen trials' motion of a giant-swing experiment, and a re-simulation that checks it.

    python -m lsq.run.trajectories --motion results/trials/swing/*/*/chunk-*.motion.parquet \
        --table results/tables/swing.parquet \
        --conditions results/tables/swing.conditions.yaml \
        --trials results/stats/swing/trials.csv --output results/trajectories/swing.parquet

The experiment's trial jobs record the last learning episode of every trial, step by step
(``motion=`` of ``lsq.run.trial``, ``--motion`` of ``lsq.run.batch``).  Chosen per
condition: the typical trial (median final reward) and the most stagnant trial; their
rows, with their ``role``, are the output.

A trial's numbers depend only on its config and seed (:mod:`lsq.seeding`), so running it
again alone reproduces it exactly.  Every run checks that on one trial: the first
condition's typical trial is re-simulated alone from its resolved config, and its episode
rewards must equal the table's and its recorded episode the motion's, bit for bit
(``ReproductionError`` otherwise, and nothing is written).  One trial, not every chosen
one: a paper-scale re-simulation costs about 20 s a trial (docs/design.md).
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

LABELS = ("problem", "condition", "role")


class ReproductionError(RuntimeError):
    """A re-simulated trial did not reproduce the results table or the recorded motion."""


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


def chosen_motion(motion: pd.DataFrame, chosen: pd.DataFrame, problem: str) -> pd.DataFrame:
    """Return the recorded rows of the ``chosen`` (condition, trial, role) of ``problem``,
    each with its role; a chosen trial missing from ``motion`` is an error naming it."""
    frames = []
    for row in chosen.itertuples():
        rows = motion[
            (motion["problem"] == problem)
            & (motion["condition"] == row.condition)
            & (motion["trial"] == row.trial)
        ]
        if rows.empty:
            raise ValueError(
                f"the recorded motion holds no trial {row.trial} of condition "
                f"{row.condition!r} (problem {problem!r}): re-run its trial job"
            )
        frames.append(rows.assign(role=row.role))
    return pd.concat(frames, ignore_index=True)


def check_reproduction(config: dict, table: pd.DataFrame, recorded: pd.DataFrame) -> None:
    """Re-simulate the one trial of ``recorded`` (its rows of one problem and condition)
    alone from ``config``; raise ReproductionError unless its episode rewards equal
    ``table``'s and its last episode ``recorded``'s, column by column, bit for bit."""
    problem, condition, trial = (recorded[k].iloc[0] for k in ("problem", "condition", "trial"))
    expected = table[
        (table["problem"] == problem)
        & (table["condition"] == condition)
        & (table["trial"] == trial)
    ]
    again = resimulate(config, [int(trial)], expected)
    mine = recorded[again.columns].reset_index(drop=True)
    for column in again.columns:
        if not np.array_equal(again[column].to_numpy(), mine[column].to_numpy()):
            raise ReproductionError(
                f"trial {trial} of {condition!r} re-simulated alone differs from its recorded "
                f"motion in {column!r}"
            )


def main(argv: list[str] | None = None) -> None:
    """Command line: pick the chosen trials' motion, check one trial by re-simulation, save."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--motion", nargs="+", required=True, help="the trial jobs' motion")
    parser.add_argument("--table", required=True)
    parser.add_argument("--conditions", required=True)
    parser.add_argument("--trials", required=True)
    parser.add_argument("--output", required=True)
    args = parser.parse_args(argv)
    motion = pd.concat([io.read_table(path) for path in args.motion], ignore_index=True)
    table = io.read_table(args.table)
    with open(args.conditions) as handle:
        configs = yaml.safe_load(handle)
    per_trial = pd.read_csv(args.trials)
    problem = per_trial["problem"].iloc[0]
    per_trial = per_trial[per_trial["problem"] == problem]
    try:
        picked = chosen_motion(motion, choose(per_trial), problem)
    except ValueError as error:
        parser.error(str(error))
    first = picked[picked["role"] == "typical"]
    first = first[first["condition"] == first["condition"].iloc[0]]
    check_reproduction(configs[problem][first["condition"].iloc[0]], table, first)
    columns = [c for c in picked.columns if c not in ("experiment", "seed", *LABELS)]
    io.write_table(args.output, picked[[*columns, *LABELS]])
    print(f"{picked.groupby(['condition', 'role']).ngroups} trajectories -> {args.output}")


def _value(value) -> str:
    from lsq.run.plan import format_value

    return "null" if value is None else format_value(value)


if __name__ == "__main__":
    main()
