"""Benchmark: cost per trial per control step of MuJoCo alone, the lockstep engine, and
the per-step ``env.step`` loop, on dm_control's acrobot, measured side by side.

``python -m lsq.bench acrobot --json FILE``.  The same three measurements as the giant
swing's (``lsq.bench.lockstep``), on the suite's model (one physics step per control step):
(a) ``mujoco.rollout`` of random elbow torques from hanging still; (b)
``lsq.acrobot.engine.LockstepEngine.step``; (c) ``dm_control.suite.load("acrobot",
"swingup")``'s ``env.step``.  Targets: engine_over_physics <= 1.25 (naive_over_engine is
reported, no target).
"""

from __future__ import annotations

import argparse

import numpy as np

from lsq.acrobot.config import AcrobotTaskConfig
from lsq.acrobot.domain import load
from lsq.acrobot.engine import LockstepEngine, open_loop_physics
from lsq.bench import lockstep


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the benchmark's options to ``parser``."""
    lockstep.add_arguments(parser, trials=100, steps=1000, threads=1)


def measure(args: argparse.Namespace) -> dict:
    """Return the per-trial, per-control-step costs (microseconds) and their ratios."""
    cfg = AcrobotTaskConfig()
    return lockstep.measure(
        args,
        cfg,
        commands=np.asarray(cfg.torques, dtype=float)[:, None],
        open_loop_physics=open_loop_physics,
        engine_class=LockstepEngine,
        load=load,
        substeps=1,
    )
