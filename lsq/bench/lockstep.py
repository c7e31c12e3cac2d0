"""The three side-by-side measurements of a lockstep domain's benchmark (``lsq.bench.swing``,
``lsq.bench.acrobot``): cost per trial per control step of

(a) physics: open-loop ``mujoco.rollout`` of random commands on the engine's threads, the
    floor for any simulator;
(b) engine: the domain's ``LockstepEngine.step`` with a vectorised uniform-random agent
    (reward, flags and discretisation included);
(c) naive: the domain's dm_control ``env.step`` per trial per step with a per-step Python
    agent: the loop a user would write.

A domain may add other open-loop baselines (``baselines``: name -> a function like
``open_loop_physics``), each run right after (a) on the same controls and reported as
``{name}_physics_us_per_trial_step`` and ``engine_over_{name}_physics``.

With ``repeats`` k, (a), (b) and (c) run k times in turn and each cost is the fastest of its
k: on a shared machine another process's burst slows one measurement, never speeds one up,
so the minimum is the least disturbed (the ratios are of the minima).
"""

from __future__ import annotations

import argparse
import resource
import time
from collections.abc import Callable

import numpy as np


def add_arguments(
    parser: argparse.ArgumentParser, *, trials: int, steps: int, threads: int
) -> None:
    """Add the options every lockstep benchmark has, with the domain's defaults."""
    parser.add_argument("--trials", type=int, default=trials, help="chunk size (trials)")
    parser.add_argument("--steps", type=int, default=steps, help="control steps per trial")
    parser.add_argument("--threads", type=int, default=threads)
    parser.add_argument("--naive-trials", type=int, default=2, help="trials of the naive loop")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3, help="take the fastest of these")


def measure(
    args: argparse.Namespace,
    cfg,
    *,
    commands: np.ndarray,
    open_loop_physics: Callable,
    engine_class: type,
    load: Callable,
    substeps: int,
    baselines: dict[str, Callable] | None = None,
) -> dict:
    """Return the per-trial, per-control-step costs (microseconds, the fastest of
    ``args.repeats``) and their ratios; ``commands[a]`` is action ``a``'s control vector."""
    baselines = baselines or {}
    runs = [
        _measure_once(args, cfg, commands, open_loop_physics, engine_class, load, baselines)
        for _ in range(max(1, args.repeats))
    ]
    physics_us, engine_us, naive_us = (min(run[k] for run in runs) for k in range(3))
    extra = {}
    for k, name in enumerate(baselines, start=3):
        baseline_us = min(run[k] for run in runs)
        extra[f"{name}_physics_us_per_trial_step"] = baseline_us
        extra[f"engine_over_{name}_physics"] = engine_us / baseline_us
    return {
        "physics_us_per_trial_step": physics_us,
        "engine_us_per_trial_step": engine_us,
        "naive_us_per_trial_step": naive_us,
        "engine_over_physics": engine_us / physics_us,
        "naive_over_engine": naive_us / engine_us,
        "chunk_size": args.trials,
        "threads": args.threads,
        "control_steps": args.steps,
        "substeps": substeps,
        "repeats": len(runs),
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        **extra,
    }


def _measure_once(args, cfg, commands, open_loop_physics, engine_class, load, baselines):
    """Return one run's physics, engine and naive costs per trial-step (microseconds),
    then the other baselines' in order."""
    rng = np.random.default_rng(args.seed)
    n, steps = args.trials, args.steps
    per_trial_step = 1e6 / (n * steps)

    controls = commands[rng.integers(len(commands), size=(n, steps))]
    start = time.perf_counter()
    open_loop_physics(cfg, controls, threads=args.threads)
    physics_us = (time.perf_counter() - start) * per_trial_step
    baseline_us = []
    for baseline in baselines.values():
        start = time.perf_counter()
        baseline(cfg, controls, threads=args.threads)
        baseline_us.append((time.perf_counter() - start) * per_trial_step)

    with engine_class(cfg, n, threads=args.threads) as engine:
        engine.reset()
        start = time.perf_counter()
        for _ in range(steps):
            engine.step(rng.integers(engine.n_actions, size=n))
        engine_us = (time.perf_counter() - start) * per_trial_step

    env = load(cfg)
    start = time.perf_counter()
    for _ in range(args.naive_trials):
        env.reset()
        for _ in range(steps):
            action = int(rng.integers(len(commands)))  # a per-step Python agent
            env.step(commands[action])
    naive_us = (time.perf_counter() - start) * 1e6 / (args.naive_trials * steps)
    return physics_us, engine_us, naive_us, *baseline_us
