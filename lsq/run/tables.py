"""Merge the chunk tables of one experiment into one table, and collect their configs.

    python -m lsq.run.tables --output results/tables/bandit.parquet \
        --conditions results/tables/bandit.conditions.yaml results/trials/bandit/*/*/*.parquet

The merged table is the tidy results of the experiment (schema: results/README.md).  The
conditions file records, for each (problem, condition), the resolved task and agent
config that every chunk of it ran with (chunks must agree), for the report.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import yaml

from lsq import io
from lsq.run.trial import config_path

LABELS = ["experiment", "problem", "condition", "trial"]


def resolved_configs(tables: list[str]) -> dict:
    """Return {problem: {condition: {task, agent, seed}}} from the configs beside ``tables``.

    A config file holds one YAML document per problem its chunk simulated (one, or a
    batch's several: ``lsq.run.batch``).
    """
    out: dict = {}
    for table in tables:
        path = config_path(table)
        try:
            documents = [d for d in yaml.safe_load_all(path.read_text()) if d is not None]
            if not documents:
                raise ValueError("no config in it")
            entries = [
                (
                    (cfg["problem"], cfg["condition"]),
                    {"task": cfg["task"], "agent": cfg["agent"], "seed": cfg["seed"]},
                )
                for cfg in documents
            ]
        except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError) as error:
            raise io.ResultsFileError(f"{path}: unreadable trial config ({error})") from error
        for key, entry in entries:
            seen = out.setdefault(key[0], {}).setdefault(key[1], entry)
            if seen != entry:
                raise io.ResultsFileError(f"{path}: config differs from another chunk of {key}")
    return out


def merge(tables: list[str]) -> io.pd.DataFrame:
    """Return the concatenated, sorted table of all chunks; duplicate trials are an error."""
    table = io.read_tables(tables, LABELS)
    keys = [
        c
        for c in ("experiment", "problem", "condition", "trial", "step", "episode")
        if c in table.columns
    ]
    duplicated = table.duplicated(keys)
    if duplicated.any():
        raise io.ResultsFileError(f"duplicate rows for {table.loc[duplicated, keys].head(3)}")
    return table.sort_values(keys, kind="stable").reset_index(drop=True)


def main(argv: list[str] | None = None) -> None:
    """Command line: merge chunk tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", required=True)
    parser.add_argument("--conditions", required=True)
    parser.add_argument("tables", nargs="+")
    args = parser.parse_args(argv)
    table = merge(args.tables)
    configs = resolved_configs(args.tables)
    io.write_text(args.conditions, yaml.safe_dump(configs, sort_keys=False))
    io.write_table(args.output, table)
    print(f"{len(table)} rows from {len(args.tables)} chunks -> {Path(args.output)}")


if __name__ == "__main__":
    main()
