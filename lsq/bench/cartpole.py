"""Benchmark: cost per trial per control step of MuJoCo alone, the lockstep engine, and
the per-step ``env.step`` loop, on dm_control's cartpole swing-up, measured side by side.

``python -m lsq.bench cartpole --json FILE``.  The same three measurements as the other
lockstep domains' (``lsq.bench.lockstep``), on the suite's model (one physics step per
control step), 50 trials by default: (a) ``mujoco.rollout`` of random slide-motor controls
from hanging still; (b) ``lsq.cartpole.engine.LockstepEngine.step``; (c)
``dm_control.suite.load("cartpole", "swingup")``'s ``env.step``.  Targets:
engine_over_physics <= 1.25 (naive_over_engine is reported, no target).
"""

from __future__ import annotations

import argparse

import numpy as np

from lsq.bench import lockstep
from lsq.cartpole.config import CartpoleTaskConfig
from lsq.cartpole.domain import load
from lsq.cartpole.engine import LockstepEngine, open_loop_physics


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the benchmark's options to ``parser``."""
    lockstep.add_arguments(parser, trials=50, steps=1000, threads=1)


def measure(args: argparse.Namespace) -> dict:
    """Return the per-trial, per-control-step costs (microseconds) and their ratios."""
    cfg = CartpoleTaskConfig()
    return lockstep.measure(
        args,
        cfg,
        commands=np.asarray(cfg.forces, dtype=float)[:, None],
        open_loop_physics=open_loop_physics,
        engine_class=LockstepEngine,
        load=load,
        substeps=1,
    )
