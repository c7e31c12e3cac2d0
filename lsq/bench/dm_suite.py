"""Benchmark: cost per trial per control step of ``task=dm_suite`` (the generic suite task)
against the suite's environments stepped alone with the same actions, side by side.

``python -m lsq.bench dm_suite --json FILE``.  On the worked example's task (the suite's
pendulum swingup, ``config/hydra/task/dm_pendulum.yaml``), ``--trials`` trials (default
50) and ``--steps`` control steps (default 1000, one episode of the suite's): (a) engine:
``lsq.dm_suite.engine.LockstepEngine.step`` on the chunk, uniformly random discrete
actions drawn beforehand, the trials reset from their own seeds (its observation reads,
discretisation, target flags and checks included); (b) suite: one ``suite.load(domain,
task, task_kwargs={"random": seed})`` environment per trial, each reset and stepped alone
through the same actions (their declared values), nothing read from its ``TimeStep``s:
the floor the engine adds to; besides, (c) the same environments stepped in turn, one step
of each per control step as the engine steps them, nothing read
(``suite_in_turn_us_per_trial_step``, ``engine_over_suite_in_turn``: the engine's own work
apart from the cost of that order, the caches holding 50 environments instead of one).
All are timed in the process's CPU time
(``time.process_time``: what the shared machine gives other processes is not counted),
in turn, ``--block`` control steps at a time (default 50), so that what load remains
(caches, the other hardware thread) falls on all alike; with ``--repeats`` k the whole
run is made k times and each cost is the fastest of its k.  Target: engine_over_suite <=
1.3.
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the benchmark's options to ``parser``."""
    parser.add_argument("--trials", type=int, default=50, help="chunk size (trials)")
    parser.add_argument("--steps", type=int, default=1000, help="control steps per trial")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3, help="take the fastest of these")
    parser.add_argument(
        "--block", type=int, default=50, help="control steps of each in turn (interleaved)"
    )


def task_config():
    """Return the worked example's task config (``task=dm_pendulum``)."""
    from lsq.run import config

    return config.to_trial(config.compose(["task=dm_pendulum", "agent=q_egreedy"])).task


def measure(args: argparse.Namespace) -> dict:
    """Return the per-trial, per-control-step costs (microseconds) and their ratio."""
    from importlib.metadata import version

    from lsq.dm_suite.engine import LockstepEngine, load

    cfg = task_config()
    n, steps = args.trials, args.steps
    rng = np.random.default_rng(args.seed)
    actions = rng.integers(len(cfg.action_values), size=(steps, n))
    seeds = rng.integers(2**32, size=n)
    values = [np.array(v) for v in cfg.action_values]
    engine = LockstepEngine(cfg, n)
    envs = [load(cfg, int(seed)) for seed in seeds]
    in_turn = [load(cfg, int(seed)) for seed in seeds]
    block = max(1, min(args.block, steps))
    engine_runs, suite_runs, in_turn_runs = [], [], []
    with engine:
        for _ in range(max(1, args.repeats)):
            engine.reset(seeds)
            for env, seed in zip(envs + in_turn, [*seeds, *seeds], strict=True):
                env.task.random.seed(int(seed))
                env.reset()
            engine_s = suite_s = in_turn_s = 0.0
            for first in range(0, steps, block):  # the two in turn, block by block
                last = min(first + block, steps)
                start = time.process_time()
                for t in range(first, last):
                    engine.step(actions[t])
                engine_s += time.process_time() - start
                start = time.process_time()
                for i, env in enumerate(envs):
                    step = env.step
                    for t in range(first, last):
                        step(values[actions[t, i]])
                suite_s += time.process_time() - start
                start = time.process_time()
                for t in range(first, last):
                    row = actions[t]
                    for i, env in enumerate(in_turn):
                        env.step(values[row[i]])
                in_turn_s += time.process_time() - start
            engine_runs.append(engine_s * 1e6 / (n * steps))
            suite_runs.append(suite_s * 1e6 / (n * steps))
            in_turn_runs.append(in_turn_s * 1e6 / (n * steps))
    for env in envs + in_turn:
        env.close()
    engine_us, suite_us, in_turn_us = min(engine_runs), min(suite_runs), min(in_turn_runs)
    return {
        "engine_us_per_trial_step": engine_us,
        "suite_us_per_trial_step": suite_us,
        "engine_over_suite": engine_us / suite_us,
        "suite_in_turn_us_per_trial_step": in_turn_us,
        "engine_over_suite_in_turn": engine_us / in_turn_us,
        "task": f"{cfg.domain} {cfg.task}",
        "chunk_size": n,
        "control_steps": steps,
        "repeats": len(engine_runs),
        "block": block,
        "dm_control_version": version("dm-control"),
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }
