"""Bandit speed: the vectorised simulation against the plain per-step loop, side by side.

Both simulate the same agent on the same problem with the same trial seeds and horizon;
the vectorised one runs ``--runs`` trials at once, the loop its first ``--loop-runs``
(the loop is slow).  Times are per run-step (one pull of one run), best of ``--repeats``,
and the loop's rows are checked equal to the vectorised ones for its trials.

``peak_rss_mb`` is the peak resident memory of a fresh process that runs one trial job
(``lsq.run.trial``) on a paper-scale chunk: ``--memory-runs`` runs x ``--memory-horizon``
pulls of LS on ``--probs``; measured apart so that the timings above do not inflate it.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import pandas as pd

from lsq.bandits.config import SCHEMAS, BanditTaskConfig
from lsq.bandits.loop import run_loop
from lsq.bandits.simulate import run_chunk
from lsq.seeding import trial_seeds

# The whole paper-scale bandit study, in run-steps, for the projected wall time.
PAPER_SCALE_RUN_STEPS = 5e8


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--runs", type=int, default=1000, help="runs simulated at once")
    parser.add_argument("--loop-runs", type=int, default=2, help="runs of the plain loop")
    parser.add_argument("--horizon", type=int, default=10000, help="pulls per run (the task's)")
    parser.add_argument("--probs", type=float, nargs="+", default=[0.6, 0.4])
    parser.add_argument("--repeats", type=int, default=2, help="best of this many timings of each")
    parser.add_argument(
        "--agents",
        nargs="+",
        default=[name for name in SCHEMAS["agent"] if name != "thompson"],
        choices=list(SCHEMAS["agent"]),
        help="default: all but thompson, whose Beta inversions dominate both versions (slow)",
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--memory-runs", type=int, default=500, help="runs of the memory chunk (paper: 500)"
    )
    parser.add_argument(
        "--memory-horizon", type=int, default=10000, help="pulls per run of the memory chunk"
    )


def measure_agent(task, agent, args) -> dict:
    """Return the per-run-step times of one agent, vectorised and looped, and their ratio.

    The two are timed alternately, best of ``args.repeats`` each, so that a change in the
    machine's load hits both alike; ``cpu_*`` use this process's CPU time instead of wall
    time, which a busy machine disturbs less.
    """
    seeds = trial_seeds(args.seed, 0, args.runs)
    trials = list(range(args.runs))
    loop_trials = trials[: args.loop_runs]
    tables = {}
    wall = {"vectorized": float("inf"), "loop": float("inf")}
    cpu = dict(wall)
    for _ in range(args.repeats):
        for kind, simulate in (
            ("vectorized", lambda: run_chunk(task, agent, seeds, trials)),
            ("loop", lambda: run_loop(task, agent, seeds[: args.loop_runs], loop_trials)),
        ):
            start, start_cpu = time.perf_counter(), time.process_time()
            tables[kind] = simulate()
            wall[kind] = min(wall[kind], time.perf_counter() - start)
            cpu[kind] = min(cpu[kind], time.process_time() - start_cpu)
    same = tables["vectorized"][tables["vectorized"].trial.isin(loop_trials)]
    pd.testing.assert_frame_equal(same.reset_index(drop=True), tables["loop"], check_exact=True)
    run_steps = {"vectorized": args.runs * task.horizon, "loop": args.loop_runs * task.horizon}
    result = {}
    for clock, seconds in (("", wall), ("cpu_", cpu)):
        vectorized_us = seconds["vectorized"] / run_steps["vectorized"] * 1e6
        loop_us = seconds["loop"] / run_steps["loop"] * 1e6
        result[f"{clock}vectorized_us_per_run_step"] = vectorized_us
        result[f"{clock}loop_us_per_run_step"] = loop_us
        result[f"{clock}speedup"] = loop_us / vectorized_us
    result["identical_choices"] = True
    return result


# Run in a fresh interpreter by peak_memory: one trial job in-process, then its peak RSS.
_MEMORY_CHILD = """
import json, resource, sys
from lsq.run import trial
imported = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
sys.argv = ["lsq.run.trial", *json.loads(sys.argv[1])]
trial.main()
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"imported_kib": imported, "peak_kib": peak}))
"""


def peak_memory(runs: int, horizon: int, probs: list[float], agent: str = "ls", seed: int = 0):
    """Return the peak RSS (MiB) of a fresh process running one trial job, and its baseline.

    The job is ``lsq.run.trial``'s Hydra app, as Snakemake runs it, on one chunk of ``runs``
    runs of ``horizon`` pulls (the task's default checkpoints), its table written to a
    temporary directory.  ``ru_maxrss`` is in KiB on Linux.  The baseline is the peak
    after the imports, before the simulation.
    """
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        overrides = [
            "task=bandit",
            f"agent={agent}",
            f"task.probs=[{','.join(map(str, probs))}]",
            f"task.horizon={horizon}",
            f"seed={seed}",
            f"trials.count={runs}",
            "progress=false",
            f"output={tmp}/chunk.parquet",
        ]
        child = subprocess.run(
            [sys.executable, "-c", _MEMORY_CHILD, json.dumps(overrides)],
            check=True,
            capture_output=True,
            text=True,
        )
    out = json.loads(child.stdout.strip().splitlines()[-1])
    return {
        "peak_rss_mb": out["peak_kib"] / 1024,
        "imported_rss_mb": out["imported_kib"] / 1024,
        "memory_chunk": {"runs": runs, "horizon": horizon, "probs": probs, "agent": agent},
    }


def measure(args: argparse.Namespace) -> dict:
    task = BanditTaskConfig(probs=list(args.probs), horizon=args.horizon, checkpoints=100)
    agents = {}
    for name in args.agents:
        agents[name] = measure_agent(task, SCHEMAS["agent"][name](), args)
        print(f"{name}: {agents[name]}", file=sys.stderr, flush=True)
    headline = agents["ls"] if "ls" in agents else next(iter(agents.values()))
    cores = os.cpu_count() or 1
    memory = peak_memory(args.memory_runs, args.memory_horizon, list(args.probs), "ls", args.seed)
    print(f"memory: {memory}", file=sys.stderr, flush=True)
    return {
        **{key: value for key, value in headline.items() if key != "identical_choices"},
        "agent": "ls" if "ls" in agents else args.agents[0],
        "paper_scale_run_steps": PAPER_SCALE_RUN_STEPS,
        "paper_scale_minutes_on_all_cores": PAPER_SCALE_RUN_STEPS
        * headline["vectorized_us_per_run_step"]
        / 1e6
        / 60
        / cores,
        "cores": cores,
        **memory,
        "settings": {
            "runs": args.runs,
            "loop_runs": args.loop_runs,
            "horizon": args.horizon,
            "probs": list(args.probs),
            "repeats": args.repeats,
        },
        "agents": agents,
    }
