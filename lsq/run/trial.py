"""The Hydra app that simulates one chunk of trials of one condition.

    python -m lsq.run.trial task=bandit agent=ls task.probs=[0.6,0.4] trials.count=100 \
        output=results/trials/demo.parquet

It writes one tidy table (Parquet) and, beside it, the resolved config (same name,
``.yaml``); with ``motion=PATH`` (a lockstep task), also the last learning episode of
every trial, step by step (``lsq.run.trajectories`` picks the figures' trials from it).
Each is written atomically, so an interrupted run leaves nothing behind.
"""

from __future__ import annotations

import importlib
import logging
import sys
import time
from pathlib import Path

import hydra
import pandas as pd
from omegaconf import DictConfig, OmegaConf

from lsq import io, registry, seeding
from lsq.run import config as lsq_config
from lsq.validation import ConfigError

log = logging.getLogger("lsq.run.trial")


def simulators() -> dict[str, str]:
    """Return {task name: its simulator}, a module exposing run_chunk(task, agent, seeds,
    trial_ids, ...) and, where chunks can share one simulation, run_chunks([(task, agent,
    seeds, trial_ids)]) (``lsq.registry``; the lockstep domains share one, the TD
    learning loop; also the module attribute ``SIMULATORS``)."""
    return {name: spec.simulator for name, spec in registry.tasks().items()}


def threaded() -> tuple[str, ...]:
    """Return the tasks whose simulator takes MuJoCo's thread count (``THREADED``)."""
    return tuple(name for name, spec in registry.tasks().items() if spec.threaded)


def __getattr__(name: str):
    if name == "SIMULATORS":
        return simulators()
    if name == "THREADED":
        return threaded()
    raise AttributeError(f"module 'lsq.run.trial' has no attribute {name!r}")


LABELS = ("experiment", "problem", "condition")


def config_path(output: str | Path) -> Path:
    """Return where the resolved config of the results table ``output`` is saved."""
    return Path(output).with_suffix(".yaml")


def run(cfg: DictConfig) -> pd.DataFrame:
    """Simulate the chunk described by the composed ``cfg``; return its labelled table."""
    return run_many([cfg])[0]


def run_many(cfgs: list[DictConfig]) -> list[pd.DataFrame]:
    """Simulate several chunks in one process; return their labelled tables, in order.

    Chunks of one task go to its simulator's ``run_chunks`` where it has one (the bandit
    simulator stacks chunks that can share one vectorised simulation); each chunk's
    table is the same as when it runs alone.
    """
    return [table for table, _ in simulate_many(cfgs)]


def simulate_many(
    cfgs: list[DictConfig], *, record_last: bool = False
) -> list[tuple[pd.DataFrame, pd.DataFrame | None]]:
    """``run_many``, each chunk's table with its recorded motion: with ``record_last``, the
    last learning episode of every trial, step by step, labelled as the table (a lockstep
    task's simulator's ``run_chunks_recorded``; ``lsq.td.learn``), else None."""
    trials = [lsq_config.to_trial(cfg) for cfg in cfgs]
    results: list[tuple | None] = [None] * len(trials)
    for name in dict.fromkeys(trial.task.name for trial in trials):
        simulator = importlib.import_module(registry.task(name).simulator)
        mine = [i for i, trial in enumerate(trials) if trial.task.name == name]
        items = [chunk_of(trials[i]) for i in mine]
        kwargs = {"progress": trials[mine[0]].progress}
        if registry.task(name).threaded:
            kwargs["threads"] = trials[mine[0]].threads
        if record_last:
            if not hasattr(simulator, "run_chunks_recorded"):
                raise ConfigError(f"task={name!r} records no motion (its simulator cannot)")
            pairs = [
                (r.episodes, r.trajectories) for r in simulator.run_chunks_recorded(items, **kwargs)
            ]
        elif hasattr(simulator, "run_chunks"):
            pairs = [(table, None) for table in simulator.run_chunks(items, **kwargs)]
        else:
            pairs = [(simulator.run_chunk(*item, **kwargs), None) for item in items]
        for i, (table, motion) in zip(mine, pairs, strict=True):
            motion = None if motion is None else labelled(motion, trials[i])
            results[i] = (labelled(table, trials[i]), motion)
    return results


def chunk_of(trial) -> tuple:
    """Return a simulator's arguments (task, agent, seeds, trial ids) for a trial config."""
    trial_ids = list(range(trial.trials.first, trial.trials.first + trial.trials.count))
    seeds = [seeding.trial_seed(trial.seed, i) for i in trial_ids]
    return trial.task, trial.agent, seeds, trial_ids


def labelled(table: pd.DataFrame, trial) -> pd.DataFrame:
    """Return ``table`` with the experiment, problem, condition and seed columns added."""
    for label in LABELS:
        table.insert(0, label, getattr(trial, label))
    table["seed"] = trial.seed
    return table


def save(cfg: DictConfig, table: pd.DataFrame, motion: pd.DataFrame | None = None) -> None:
    """Write the recorded motion (``cfg.motion``), the resolved config and the table, each
    atomically."""
    if cfg.motion is not None:
        io.write_table(cfg.motion, motion)
    io.write_text(config_path(cfg.output), OmegaConf.to_yaml(cfg, resolve=True))
    io.write_table(cfg.output, table)


def describe(cfgs: list[DictConfig]) -> str:
    """Return which experiment, problem(s), condition(s) and seed ``cfgs`` simulate."""
    first = cfgs[0]
    parts = [f"experiment {first.experiment}"]
    for key in ("problem", "condition"):
        names = list(dict.fromkeys(str(cfg[key]) for cfg in cfgs))
        parts.append(f"{key}{'s' if len(names) > 1 else ''} {', '.join(names)}")
    return ", ".join([*parts, f"seed {first.seed}"])


def exit_code(error: Exception, where: str) -> int | None:
    """Log a failure the pipeline expects in the job ``where`` (see ``describe``) and
    return its exit status (None: re-raise).

    2: an invalid config; 3: a diverged simulation, never recorded as a result.
    """
    if isinstance(error, ConfigError):
        log.error("invalid config (%s): %s", where, error)
        return 2
    # Matched by name: importing lsq.engine here would load MuJoCo into every
    # bandit job.
    if type(error).__name__ == "SimulationDiverged":
        log.error("%s: %s", where, error)
        return 3
    return None


lsq_config.register()


@hydra.main(config_path=str(lsq_config.CONFIG_DIR), config_name="trial", version_base="1.3")
def main(cfg: DictConfig) -> None:
    """Entry point: simulate, then save."""
    start = time.perf_counter()
    try:
        [(table, motion)] = simulate_many([cfg], record_last=cfg.motion is not None)
    except (ConfigError, RuntimeError) as error:
        code = exit_code(error, describe([cfg]))
        if code is None:
            raise
        sys.exit(code)  # nothing is written
    save(cfg, table, motion)
    log.info("%d rows -> %s in %.1f s", len(table), cfg.output, time.perf_counter() - start)


if __name__ == "__main__":
    main()
