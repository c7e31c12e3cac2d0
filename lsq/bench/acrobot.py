"""Benchmark: cost per trial per control step of MuJoCo alone, the lockstep engine, and
the per-step ``env.step`` loop, on dm_control's acrobot, measured side by side.

``python -m lsq.bench acrobot --json FILE``.  The same three measurements as the giant
swing's (``lsq.bench.swing``), on the suite's model (one physics step per control step):

(a) physics: open-loop ``mujoco.rollout`` of random elbow controls from hanging still,
    ``periods_per_call`` control steps per call, on the engine's threads;
(b) engine: ``lsq.acrobot.engine.LockstepEngine.step`` with a vectorised uniform-random
    agent (reward, target flag and discretisation included);
(c) naive: ``dm_control.suite.load("acrobot", "swingup")``'s ``env.step`` per trial per
    step with a per-step Python agent: the loop a user would write.
Targets: engine_over_physics <= 1.25 (naive_over_engine is reported, no target).

With ``--repeats`` k, (a), (b) and (c) run k times in turn and each cost is the fastest
of its k: on a shared machine another process's burst slows one measurement, never
speeds one up, so the minimum is the least disturbed (the ratios are of the minima).
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from lsq.acrobot.config import AcrobotTaskConfig
from lsq.acrobot.domain import load
from lsq.acrobot.engine import LockstepEngine, open_loop_physics


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the benchmark's options to ``parser``."""
    parser.add_argument("--trials", type=int, default=100, help="chunk size (trials)")
    parser.add_argument("--steps", type=int, default=1000, help="control steps per trial")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--naive-trials", type=int, default=2, help="trials of the naive loop")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3, help="take the fastest of these")


def measure(args: argparse.Namespace) -> dict:
    """Return the per-trial, per-control-step costs (microseconds, the fastest of
    ``repeats``) and their ratios."""
    runs = [measure_once(args) for _ in range(max(1, args.repeats))]
    physics_us, engine_us, naive_us = (min(r[k] for r in runs) for k in range(3))
    return {
        "physics_us_per_trial_step": physics_us,
        "engine_us_per_trial_step": engine_us,
        "naive_us_per_trial_step": naive_us,
        "engine_over_physics": engine_us / physics_us,
        "naive_over_engine": naive_us / engine_us,
        "chunk_size": args.trials,
        "threads": args.threads,
        "control_steps": args.steps,
        "substeps": 1,
        "repeats": len(runs),
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def measure_once(args: argparse.Namespace) -> tuple[float, float, float]:
    """Return one run's physics, engine and naive costs per trial-step (microseconds)."""
    cfg = AcrobotTaskConfig()
    rng = np.random.default_rng(args.seed)
    n, steps = args.trials, args.steps
    torques = np.asarray(cfg.torques)
    per_trial_step = 1e6 / (n * steps)

    controls = torques[rng.integers(len(torques), size=(n, steps))][..., None]
    start = time.perf_counter()
    open_loop_physics(cfg, controls, threads=args.threads)
    physics_us = (time.perf_counter() - start) * per_trial_step

    with LockstepEngine(cfg, n, threads=args.threads) as engine:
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
            action = int(rng.integers(len(torques)))  # a per-step Python agent
            env.step(torques[action])
    naive_us = (time.perf_counter() - start) * 1e6 / (args.naive_trials * steps)

    return physics_us, engine_us, naive_us
