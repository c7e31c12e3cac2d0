"""Benchmark: cost per trial per control step of the Acrobot-v1 lockstep engine against
gymnasium's own ``env.step`` loop, measured side by side.

``python -m lsq.bench acrobot_v1 --json FILE``.  (a) engine: ``lsq.acrobot_v1.engine.
LockstepEngine.step`` on a chunk of ``--trials`` trials (default 50) with a vectorised
uniform-random agent, the trials that reach the goal reset on their own
(``reset_trials``, as the learning loop does); (b) gymnasium: ``gymnasium.make(
"Acrobot-v1")`` (its wrappers included, as a user gets it) stepped one trial at a time by
a per-step Python agent, reset at the end of an episode.  With ``--repeats`` k both run k
times in turn and each cost is the fastest of its k (a shared machine's bursts only slow
a measurement).  Target: gymnasium_over_engine >= 10.
"""

from __future__ import annotations

import argparse
import resource
import time

import gymnasium as gym
import numpy as np

from lsq.acrobot_v1.config import AcrobotV1TaskConfig
from lsq.acrobot_v1.engine import LockstepEngine


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the benchmark's options to ``parser``."""
    parser.add_argument("--trials", type=int, default=50, help="chunk size (trials)")
    parser.add_argument("--steps", type=int, default=1000, help="control steps per trial")
    parser.add_argument("--gym-trials", type=int, default=2, help="trials of gymnasium's loop")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3, help="take the fastest of these")


def measure(args: argparse.Namespace) -> dict:
    """Return the per-trial, per-control-step costs (microseconds) and their ratio."""
    cfg = AcrobotV1TaskConfig()
    runs = [_measure_once(args, cfg) for _ in range(max(1, args.repeats))]
    engine_us, gym_us = (min(run[k] for run in runs) for k in range(2))
    return {
        "engine_us_per_trial_step": engine_us,
        "gymnasium_us_per_trial_step": gym_us,
        "gymnasium_over_engine": gym_us / engine_us,
        "chunk_size": args.trials,
        "control_steps": args.steps,
        "gymnasium_trials": args.gym_trials,
        "gymnasium_version": gym.__version__,
        "repeats": len(runs),
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def _measure_once(args: argparse.Namespace, cfg: AcrobotV1TaskConfig) -> tuple[float, float]:
    """Return one run's engine and gymnasium costs per trial-step (microseconds)."""
    rng = np.random.default_rng(args.seed)
    n, steps = args.trials, args.steps
    starts = [np.random.default_rng([args.seed, i]) for i in range(n)]

    with LockstepEngine(cfg, n) as engine:
        engine.reset(engine.domain.draw_initial(starts))
        start = time.perf_counter()
        for _ in range(steps):
            outcome = engine.step(rng.integers(engine.n_actions, size=n))
            if outcome.terminal.any():
                ended = outcome.terminal.copy()
                rngs = [starts[i] for i in np.flatnonzero(ended)]
                engine.reset_trials(ended, engine.domain.draw_initial(rngs))
        engine_us = (time.perf_counter() - start) * 1e6 / (n * steps)

    env = gym.make("Acrobot-v1")
    env.reset(seed=args.seed)
    start = time.perf_counter()
    for _ in range(args.gym_trials):
        env.reset()
        for _ in range(steps):
            action = int(rng.integers(3))  # a per-step Python agent
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
    gym_us = (time.perf_counter() - start) * 1e6 / (args.gym_trials * steps)
    env.close()
    return engine_us, gym_us
