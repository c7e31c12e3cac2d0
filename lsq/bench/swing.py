"""Benchmark: cost per trial per control step of MuJoCo alone, the lockstep engine, and
the naive dm_control loop, measured side by side on the same model, steps and substeps.

``python -m lsq.bench swing --json FILE``.  The three measurements of
``lsq.bench.lockstep`` on the giant swing: (a) ``mujoco.rollout`` of random servo targets;
(b) ``LockstepEngine.step``; (c) ``dm_control`` ``env.step``.  Targets:
engine_over_physics <= 1.25 and naive_over_engine >= 10.
"""

from __future__ import annotations

import argparse

from lsq.bench import lockstep
from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.domain import load, posture_targets
from lsq.swing.engine import LockstepEngine, open_loop_physics


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the benchmark's options to ``parser``."""
    lockstep.add_arguments(parser, trials=200, steps=500, threads=2)


def measure(args: argparse.Namespace) -> dict:
    """Return the per-trial, per-control-step costs (microseconds) and their ratios."""
    cfg = GiantSwingTaskConfig()
    return lockstep.measure(
        args,
        cfg,
        commands=posture_targets(cfg),
        open_loop_physics=open_loop_physics,
        engine_class=LockstepEngine,
        load=load,
        substeps=cfg.substeps,
    )
