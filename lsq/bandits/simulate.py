"""Vectorised simulation of many bandit runs at once; tidy metrics at checkpoints.

Random numbers, per run (``lsq.seeding``): the TASK stream first draws the K arm
probabilities when ``prior=uniform``, then K uniforms per step, ``U[t, i]``; a pull of
arm i at step t wins iff ``U[t, i] < p[i]``.  Every agent therefore sees the same reward
table on the same trial (common random numbers).  The AGENT stream gives the agent's
``uniforms_per_step`` uniforms per step.  Each run draws from its own Generators, in
blocks of steps, so a run's numbers (and results) do not depend on the chunk it runs in.
"""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd
from tqdm import tqdm

from lsq.bandits.agents import make_agent
from lsq.bandits.config import BanditTaskConfig
from lsq.seeding import AGENT, TASK, stream

# A block's uniforms take at most about this many float64s (32 MiB); results do not
# depend on it, because each run's stream is read in order whatever the block length.
BLOCK_FLOATS = 1 << 22
MAX_BLOCK_STEPS = 1024


def checkpoint_steps(horizon: int, checkpoints: int) -> np.ndarray:
    """Return the pull counts at which metrics are recorded: k T // C for k = 1 .. C."""
    return np.arange(1, checkpoints + 1, dtype=np.int64) * horizon // checkpoints


def arm_probabilities(task: BanditTaskConfig, task_rngs: list[np.random.Generator]):
    """Return p [runs, arms]: the fixed probs, or K i.i.d. U(0, 1) from each TASK stream."""
    if task.prior == "fixed":
        return np.tile(np.asarray(task.probs, dtype=np.float64), (len(task_rngs), 1))
    return np.stack([rng.random(task.arms) for rng in task_rngs])


def best_and_gap(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return per run p* (the best arm's probability) and p* minus the second best."""
    ordered = np.sort(p, axis=1)
    return ordered[:, -1], ordered[:, -1] - ordered[:, -2]


def metrics_frame(
    trial_ids, steps: np.ndarray, pulls: np.ndarray, wins: np.ndarray, p: np.ndarray
) -> pd.DataFrame:
    """Return the tidy metrics from pulls [runs, checkpoints, arms] and wins [runs, checkpoints].

    regret = sum_i n_i (p* - p_i) (the pseudo-regret sum_t p* - p[a_t]); accuracy = the
    fraction of pulls since the previous checkpoint that pulled an optimal arm.
    """
    p_best, gap = best_and_gap(p)
    delta = p_best[:, None] - p
    regret = np.einsum("rck,rk->rc", pulls, delta)
    optimal_pulls = np.einsum("rck,rk->rc", pulls, delta == 0)
    window = np.diff(steps, prepend=0)
    accuracy = np.diff(optimal_pulls, axis=1, prepend=0) / window
    runs, count = regret.shape
    return pd.DataFrame(
        {
            "trial": np.repeat(np.asarray(trial_ids, dtype=np.int64), count),
            "step": np.tile(steps, runs),
            "regret": regret.ravel().astype(np.float64),
            "accuracy": accuracy.ravel().astype(np.float64),
            "reward": wins.ravel().astype(np.float64),
            "p_best": np.repeat(p_best, count),
            "gap": np.repeat(gap, count),
        }
    )


def run_chunk(
    task: BanditTaskConfig,
    agent,
    seeds: list[np.random.SeedSequence],
    trial_ids: list[int],
    *,
    progress: bool = False,
) -> pd.DataFrame:
    """Return one row per (trial, checkpoint): trial, step, regret, accuracy, reward,
    p_best, gap, for ``agent`` (an agent config) on ``task``, one run per seed."""
    return run_chunks([(task, agent, seeds, trial_ids)], progress=progress)[0]


def run_chunks(items: list[tuple], *, progress: bool = False) -> list[pd.DataFrame]:
    """Return ``run_chunk(*item)`` for every item (task, agent, seeds, trial_ids), in order.

    Chunks with the same agent config, number of arms, horizon and checkpoints differ only
    in their arms' probabilities, so they are stacked into one vectorised simulation (a
    problem axis); each run keeps its own streams, so every table equals its chunk's
    simulated alone.
    """
    groups: dict[str, list[int]] = {}
    for i, (task, agent, seeds, trial_ids) in enumerate(items):
        if len(seeds) != len(trial_ids):
            raise ValueError(f"{len(seeds)} seeds but {len(trial_ids)} trial ids")
        groups.setdefault(repr((agent, task.n_arms, task.horizon, task.checkpoints)), []).append(i)
    tables: list[pd.DataFrame | None] = [None] * len(items)
    for members in groups.values():
        task, agent = items[members[0]][:2]
        p, task_rngs, agent_rngs, trial_ids, sizes = [], [], [], [], []
        for i in members:
            task_i, _, seeds, ids = items[i]
            rngs = [stream(seed, TASK) for seed in seeds]
            p.append(arm_probabilities(task_i, rngs))
            task_rngs += rngs
            agent_rngs += [stream(seed, AGENT) for seed in seeds]
            trial_ids += list(ids)
            sizes.append(len(ids))
        table = simulate(task, agent, np.concatenate(p), task_rngs, agent_rngs, trial_ids, progress)
        rows = np.cumsum([0, *sizes]) * task.checkpoints
        for i, start, stop in zip(members, rows[:-1], rows[1:], strict=True):
            tables[i] = table.iloc[start:stop].reset_index(drop=True)
    return tables


def simulate(
    task: BanditTaskConfig,
    agent,
    p: np.ndarray,
    task_rngs: list[np.random.Generator],
    agent_rngs: list[np.random.Generator],
    trial_ids: list[int],
    progress: bool = False,
) -> pd.DataFrame:
    """Return the metrics table of runs with arm probabilities ``p`` [runs, arms], each
    reading its rewards' uniforms from its TASK stream and the agent's from its AGENT one."""
    runs, K, T = len(p), task.n_arms, task.horizon
    policy = make_agent(agent, runs, K, gap=best_and_gap(p)[1])
    m = policy.uniforms_per_step
    steps = checkpoint_steps(T, task.checkpoints)

    pulls_at = np.zeros((runs, len(steps), K), dtype=np.int64)
    wins_at = np.zeros((runs, len(steps)), dtype=np.int64)
    wins = np.zeros(runs, dtype=np.int64)
    next_checkpoint, next_step = 0, int(steps[0])

    block = int(np.clip(BLOCK_FLOATS // (runs * (K + m)), 1, MAX_BLOCK_STEPS))
    U_task = np.empty((runs, block, K))
    U_agent = np.empty((runs, block, m))
    run_offset = np.arange(runs) * block * K  # flat index of wins_table[r, 0, 0]
    bar = tqdm(total=T, disable=not progress, file=sys.stderr, unit="step")
    for start in range(0, T, block):
        length = min(block, T - start)
        for r in range(runs):
            task_rngs[r].random(out=U_task[r, :length])
            agent_rngs[r].random(out=U_agent[r, :length])
        wins_table = (U_task < p[:, None, :]).ravel()  # [runs, block, K], flat
        for j in range(length):
            t = start + j
            arm = policy.select(t, U_agent[:, j])
            cell = arm + j * K
            cell += run_offset
            won = wins_table[cell]
            policy.update(arm, won)
            wins += won
            if t + 1 == next_step:
                pulls_at[:, next_checkpoint] = policy.n
                wins_at[:, next_checkpoint] = wins
                next_checkpoint += 1
                next_step = int(steps[min(next_checkpoint, len(steps) - 1)])
        bar.update(length)
    bar.close()
    return metrics_frame(trial_ids, steps, pulls_at, wins_at, p)
