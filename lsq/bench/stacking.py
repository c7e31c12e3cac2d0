"""Benchmark: conditions whose agents differ in options and class, each in its own engine
against all in one stacked engine (``lsq.td.learn.run_chunks``), measured side by side.

``python -m lsq.bench stacking --task giant_swing --json FILE``. The conditions are the
robustness experiment's (``swing_robustness`` in config.yaml, read by ``readings``: the
nine LS-Q readings and the two Q-learning baselines at their defaults), ``--trials``
trials each (their trial ids and seeds shared, as an experiment's conditions share
them), ``--episodes`` episodes of the task's own length and ``--greedy-evaluations``
greedy episodes. (a) separate: ``run_chunk`` of each condition in turn, one engine each
(what a job per condition simulates, less its start-up); (b) stacked: ``run_chunks`` of
all of them, one engine, the nine readings one ``LSQReadings``; (c) stacked by reading:
the same engine with an agent per reading (a ``StackedAgents`` of eleven, the stack
before ``LSQReadings``), so (c) / (b) is what one agent for the readings buys. With
``--repeats`` k the three run k times in turn and each cost is the least of its k (CPU
time, which a shared machine's bursts disturb less than wall time); every stacked table
must equal its condition's alone. Costs are per useful
trial-step: the steps the trials' episodes (greedy ones included) take, so the steps a
stacked engine spends on trials that have finished their episodes (a task whose episodes
end early) count as its cost, and ``stacked_idle_fraction`` is their share of the
stacked engine's trial-steps.
"""

from __future__ import annotations

import argparse
import resource
import time
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from lsq.run.config import CONFIG_DIR, compose, composer, to_trial
from lsq.run.plan import load_config_file
from lsq.seeding import trial_seeds
from lsq.td import agents as td_agents
from lsq.td.learn import run_chunk, run_chunks

# The experiment whose conditions are stacked: every LS-Q reading and the tuned baselines.
EXPERIMENT = "swing_robustness"
CONFIG_FILE = CONFIG_DIR.parent / "config.yaml"


def readings(path: Path = CONFIG_FILE, experiment: str = EXPERIMENT) -> dict[str, Any]:
    """Return {condition: agent config} of ``experiment`` in config.yaml: each condition's
    agent overrides composed by Hydra; a tuned condition is its group's agent at its
    defaults (the bench runs no tuning)."""
    conditions = load_config_file(path)["experiments"][experiment]["conditions"]
    out = {}
    with composer(reuse_groups=True) as compose_one:
        for name, spec in conditions.items():
            overrides = [f"agent={spec['group']}"] if isinstance(spec, dict) else list(spec)
            out[name] = to_trial(compose_one(["task=giant_swing", *overrides])).agent
    return out


def task_config(name: str):
    """Return the default task config of the lockstep task ``name`` (``task=name``)."""
    return to_trial(compose([f"task={name}", "agent=q_egreedy"])).task


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the benchmark's options to ``parser``."""
    parser.add_argument("--task", default="giant_swing", help="giant_swing, cartpole, acrobot_v1")
    parser.add_argument("--trials", type=int, default=10, help="trials per condition")
    parser.add_argument("--episodes", type=int, default=2, help="learning episodes per trial")
    parser.add_argument("--episode-steps", type=int, help="steps limit (default: the task's)")
    parser.add_argument("--greedy-evaluations", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=2, help="take the least of these")


def measure(args: argparse.Namespace) -> dict:
    """Return the per-trial-step CPU costs (microseconds) of both ways and their ratio."""
    task = task_config(args.task)
    task = replace(
        task,
        episodes=args.episodes,
        greedy_evaluations=args.greedy_evaluations,
        episode_steps=args.episode_steps or task.episode_steps,
    )
    seeds, ids = trial_seeds(args.seed, 0, args.trials), list(range(args.trials))
    agents = readings()
    items = [(task, agent, seeds, ids) for agent in agents.values()]
    separate_s, stacked_s, by_reading_s = [], [], []
    for _ in range(max(1, args.repeats)):
        start = time.process_time()
        alone = [run_chunk(*item) for item in items]
        separate_s.append(time.process_time() - start)
        start = time.process_time()
        stacked = run_chunks(items)
        stacked_s.append(time.process_time() - start)
        with readings_apart():
            start = time.process_time()
            by_reading = run_chunks(items)
            by_reading_s.append(time.process_time() - start)
        for name, a, b, c in zip(agents, alone, stacked, by_reading, strict=True):
            if not (a.equals(b) and a.equals(c)):
                raise AssertionError(f"{name}: the stacked table differs from its own")
    steps = sum(useful_steps(task, table) for table in alone)
    # The stacked engine steps every trial until the slowest one is done.
    longest = max(useful_steps(task, table[table.trial == i]) for table in alone for i in ids)
    idle = 1 - steps / (longest * len(items) * len(ids))
    separate_us, stacked_us, by_reading_us = (
        min(s) * 1e6 / steps for s in (separate_s, stacked_s, by_reading_s)
    )
    return {
        "task": args.task,
        "conditions": len(items),
        "trials_per_condition": args.trials,
        "episodes": args.episodes,
        "episode_steps": task.episode_steps,
        "greedy_evaluations": args.greedy_evaluations,
        "useful_trial_steps": steps,
        "stacked_idle_fraction": idle,  # of the stacked engine's trial-steps
        "separate_us_per_trial_step": separate_us,
        "stacked_us_per_trial_step": stacked_us,
        "separate_over_stacked": separate_us / stacked_us,
        "by_reading_us_per_trial_step": by_reading_us,
        "by_reading_over_stacked": by_reading_us / stacked_us,
        "repeats": len(separate_s),
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


@contextmanager
def readings_apart():
    """Within it, ``make_agent`` gives each LS-Q reading an agent of its own (the stack
    before ``lsq.td.agents.LSQReadings``)."""
    several = td_agents.SEVERAL_OPTIONS
    td_agents.SEVERAL_OPTIONS = {}
    try:
        yield
    finally:
        td_agents.SEVERAL_OPTIONS = several


def useful_steps(task, table: pd.DataFrame) -> int:
    """Return the control steps the episodes of ``table`` took, greedy ones included."""
    if "steps" in table:
        return int(table.steps.sum() + np.nansum(table.greedy_steps))
    greedy = [c for c in table.columns if c.startswith("greedy_")][0]
    return int((len(table) + table[greedy].notna().sum()) * task.episode_steps)
