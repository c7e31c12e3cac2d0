"""Simulate one chunk of trials of several (problem, condition) pairs, in one process.

    python -m lsq.run.batch --output results/trials/bandit_grid/batch-000/ls/chunk-000.parquet \
        --problem '["task=bandit", "task.probs=[0.15,0.05]", "agent=ls", ...]' \
        --problem '["task=bandit", "task.probs=[0.25,0.05]", "agent=ls", ...]'

Each ``--problem`` is a JSON list of the Hydra overrides that ``python -m lsq.run.trial``
would take for that problem alone.  A job per problem costs about a second of start-up
(Python, NumPy, pandas, Hydra) whatever its size; an experiment whose problems are small
(the bandit grid: 45 problems of a few seconds each) sets ``batch`` in config.yaml and
pays it once.  The bandit simulator also stacks the problems into one vectorised
simulation.  A tuning experiment with ``tuning.stack`` runs each group's candidates (one
problem, several conditions) the same way, and so does a scale's ``stack`` with an
experiment's conditions: a lockstep engine steps together the conditions of one task
config, whatever their agents, and the state variants of one physics where the task
declares them (``lsq.td.learn.run_chunks``), sharing its per-step overhead.
The table holds every pair's rows, each exactly as ``lsq.run.trial`` would compute it alone;
beside it, the resolved config of each pair, one YAML document each; with ``--motion``,
the last learning episode of every trial of every pair, step by step.
Each file is written atomically; a failure writes none.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time

import pandas as pd
import yaml
from omegaconf import OmegaConf

from lsq import io
from lsq.run import config as lsq_config
from lsq.run.trial import config_path, describe, exit_code, simulate_many
from lsq.validation import ConfigError

log = logging.getLogger("lsq.run.batch")


def parse_problem(text: str) -> list[str]:
    """Return the override list of one ``--problem`` argument (a JSON list of strings)."""
    try:
        overrides = json.loads(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(f"not JSON: {error}") from error
    if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
        raise argparse.ArgumentTypeError(f"not a JSON list of override strings: {text!r}")
    return overrides


def main(argv: list[str] | None = None) -> None:
    """Command line: compose each problem's config, simulate them together, save."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", required=True, help="the table (Parquet) to write")
    parser.add_argument("--problem", type=parse_problem, action="append", required=True)
    parser.add_argument("--threads", type=int, default=1, help="simulation threads")
    parser.add_argument(
        "--motion", help="also write the last learning episode of every trial here (Parquet)"
    )
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="[%(asctime)s][%(name)s] %(message)s")
    start = time.perf_counter()

    lsq_config.register()
    cfgs = []
    job = [f"threads={args.threads}", f"output={args.output}"]
    with lsq_config.composer() as compose:
        for overrides in args.problem:
            try:
                cfgs.append(compose([*overrides, *job]))
            except Exception as error:  # Hydra's errors name the override
                log.error("invalid config %s: %s", overrides, error)
                sys.exit(2)
    pairs = [f"{cfg.problem}/{cfg.condition}" for cfg in cfgs]
    if len(set(pairs)) != len(pairs):
        log.error("a (problem, condition) appears twice in one batch: %s", pairs)
        sys.exit(2)
    log.info("%d problems x conditions: %s", len(cfgs), ", ".join(pairs))
    try:
        results = simulate_many(cfgs, record_last=args.motion is not None)
    except (ConfigError, RuntimeError) as error:
        code = exit_code(error, describe(cfgs))
        if code is None:
            raise
        sys.exit(code)  # nothing is written
    if args.motion is not None:
        io.write_table(args.motion, pd.concat([m for _, m in results], ignore_index=True))
    documents = [OmegaConf.to_container(cfg, resolve=True) for cfg in cfgs]
    io.write_text(config_path(args.output), yaml.safe_dump_all(documents, sort_keys=False))
    table = pd.concat([t for t, _ in results], ignore_index=True)
    io.write_table(args.output, table)
    log.info("%d rows -> %s in %.1f s", len(table), args.output, time.perf_counter() - start)


if __name__ == "__main__":
    main()
