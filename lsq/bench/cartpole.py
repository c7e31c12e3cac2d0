"""Benchmark: cost per trial per control step of MuJoCo alone, the lockstep engine, and
the per-step ``env.step`` loop, on dm_control's cartpole swing-up, measured side by side.

``python -m lsq.bench cartpole --json FILE``.  The same three measurements as the other
lockstep domains' (``lsq.bench.lockstep``), on the suite's model (one physics step per
control step), 50 trials by default: (a) open-loop random slide-motor controls from
hanging still on the engine's own stepping method, ``mujoco.batch.Batch`` with each
trial's solver warmstart carried (``lsq.cartpole.engine.open_loop_physics``, 50 control
steps per call); (b) ``lsq.cartpole.engine.LockstepEngine.step``; (c)
``dm_control.suite.load("cartpole", "swingup")``'s ``env.step``; besides, the same open
loop on ``mujoco.rollout`` (the other domains' stepping method, solver cold each call) as
``rollout_physics_us_per_trial_step`` and ``engine_over_rollout_physics``.  Targets:
engine_over_physics <= 1.25 (the other ratios are reported, no target).
"""

from __future__ import annotations

import argparse

import numpy as np

from lsq.bench import lockstep
from lsq.cartpole.config import CartpoleTaskConfig
from lsq.cartpole.domain import load
from lsq.cartpole.engine import LockstepEngine, build_model, open_loop_physics, start_state
from lsq.engine import open_loop_physics as generic_open_loop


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
        baselines={"rollout": rollout_open_loop},
    )


def rollout_open_loop(cfg: CartpoleTaskConfig, controls: np.ndarray, *, threads: int = 1):
    """``open_loop_physics`` on ``mujoco.rollout`` (the solver cold every 50 steps)."""
    model = build_model(cfg)
    initial = start_state(model, controls.shape[0])
    return generic_open_loop(model, 1, controls, initial, threads=threads)
