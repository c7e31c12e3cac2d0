"""Benchmark: cost per trial-step of ``task=gymnasium``'s engine against gymnasium's own
vector env of the same kind stepped alone, measured side by side.

``python -m lsq.bench gymnasium --json FILE`` (``--task``: a task config of
``task=gymnasium``, default the worked example ``gym_cartpole``, CartPole-v1; 50 trials
by default).  Both sides are given the same uniform-random actions ([steps, trials],
drawn before either is timed) and are timed over ``--steps`` vector steps:

(a) engine: ``lsq.gym_task.engine.LockstepEngine.step`` as the learning loop steps it:
    the outcome each step (reward, flags, the checks, the discretised state, the
    metrics' angle), and each trial whose episode ended (``terminal``, or the step
    limit: the loop's test, a few array operations, is timed too) reset on its own by
    ``reset_trials`` with what ``GymDomain.draw_initial`` gives (``CONTINUE``: the next
    start from the trial's own stream), the loop's reset;
(b) vector env: ``gymnasium.make_vec(task.id, trials, vectorization_mode=...)`` of the
    kind the engine drives (``sync``: SyncVectorEnv, for CartPole-v1), as a user gets it
    (gymnasium's defaults: its own ``NEXT_STEP`` autoreset, unseeded after the first
    ``reset(seed=...)``), ``step`` alone: no outcome, no discretisation, and its
    autoreset steps (an env reset in place of a step) count as trial-steps.

``engine_over_vector_env`` is (a) / (b) (target: at most 1.3).  For information:

(c) masked resets: the same vector env as the engine builds it (SyncVectorEnv, autoreset
    ``DISABLED``, ``copy=False``), ``step`` and, where an env's episode ended
    (``terminated`` or ``truncated``), gymnasium's ``reset(options={"reset_mask":
    ended})`` (unseeded: each env's next start from its own stream), nothing else: what
    the engine asks of gymnasium, so (a) / (c) (``engine_over_masked_resets``) is the
    engine's own share and (c) / (b) what the library charges for resets the loop
    decides (``masked_resets_over_vector_env``);
(c') seeded resets: (c) with each reset seeded, a fresh draw from the trial's INITIAL
    stream (``reset(seed=[...], options={"reset_mask": ended})``): a seed per episode,
    the design the engine does not take (``seeded_resets_over_vector_env``);
(d) native: where the engine does not drive the environment's native vector env
    (``vector_entry_point``: CartPole-v1's ``CartPoleVectorEnv``, numpy over all envs
    at once), that one stepped as (b) (``native_us_per_trial_step``,
    ``engine_over_native``): not what the engine could drive (docs/gymnasium.md).

With ``--repeats`` k the sides run in turn k times (a, b, c, c', d, a, b, ...); each
cost is CPU time (``time.process_time``: a shared machine's other processes disturb it
less than wall time), reported as the least and the median of its k, and the ratios are
of the least (another process's burst only slows a measurement).
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time

import gymnasium
import numpy as np

from lsq.gym_task.engine import SEED_RANGE, LockstepEngine
from lsq.run.config import compose, to_trial
from lsq.seeding import INITIAL, stream, trial_seeds

TARGET = 1.3  # engine_over_vector_env, the target


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the benchmark's options to ``parser``."""
    parser.add_argument("--task", default="gym_cartpole", help="a task=gymnasium config")
    parser.add_argument("--trials", type=int, default=50, help="chunk size (trials)")
    parser.add_argument("--steps", type=int, default=500, help="vector steps timed")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=21, help="interleaved runs of each side")


def task_config(name: str):
    """Return the task config ``task=name`` (a ``task=gymnasium`` one)."""
    task = to_trial(compose([f"task={name}", "agent=q_egreedy"])).task
    if task.name != "gymnasium":
        raise SystemExit(f"--task {name} is task={task.name}, not a task=gymnasium config")
    return task


def measure(args: argparse.Namespace) -> dict:
    """Return the per-trial-step costs (microseconds of CPU) of each side and their ratios."""
    task = task_config(args.task)
    n, steps = args.trials, args.steps
    with LockstepEngine(task, n) as engine:
        mode = vectorization_mode(engine.env)
        n_actions = engine.n_actions
    native = mode != "vector_entry_point" and gymnasium.spec(task.id).vector_entry_point
    actions = np.random.default_rng(args.seed).integers(n_actions, size=(steps, n))
    sides = {"engine": lambda: engine_run(task, args.seed, actions)}
    sides["vector_env"] = lambda: vector_env_run(task, mode, actions, args.seed)
    if mode == "sync":
        sides["masked_resets"] = lambda: masked_resets_run(task, actions, args.seed)
        sides["seeded_resets"] = lambda: masked_resets_run(task, actions, args.seed, True)
    if native:
        sides["native"] = lambda: vector_env_run(task, "vector_entry_point", actions, args.seed)
    costs: dict[str, list[float]] = {name: [] for name in sides}
    resets = 0
    for _ in range(max(1, args.repeats)):
        for name, run in sides.items():
            seconds, count = run()
            costs[name].append(seconds * 1e6 / (n * steps))
            if name == "engine":
                resets = count
    least = {name: min(values) for name, values in costs.items()}
    result = {}
    for name, values in costs.items():
        result[f"{name}_us_per_trial_step"] = least[name]
        result[f"{name}_us_per_trial_step_median"] = statistics.median(values)
    result["engine_over_vector_env"] = least["engine"] / least["vector_env"]
    result["engine_over_vector_env_median"] = (
        result["engine_us_per_trial_step_median"] / result["vector_env_us_per_trial_step_median"]
    )
    if "masked_resets" in least:
        result["engine_over_masked_resets"] = least["engine"] / least["masked_resets"]
        result["masked_resets_over_vector_env"] = least["masked_resets"] / least["vector_env"]
        result["seeded_resets_over_vector_env"] = least["seeded_resets"] / least["vector_env"]
    if native:
        result["engine_over_native"] = least["engine"] / least["native"]
    return {
        **result,
        "target_engine_over_vector_env": TARGET,
        "env_id": task.id,
        "vectorization_mode": mode,
        "chunk_size": n,
        "control_steps": steps,
        "engine_resets_per_trial_step": resets / (n * steps),
        "repeats": len(costs["engine"]),
        "gymnasium_version": gymnasium.__version__,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def vectorization_mode(env) -> str:
    """Return the ``make_vec`` mode of the vector env ``env`` the engine drives."""
    from gymnasium.vector import AsyncVectorEnv, SyncVectorEnv

    if isinstance(env, SyncVectorEnv):
        return "sync"
    if isinstance(env, AsyncVectorEnv):
        return "async"
    return "vector_entry_point"


def engine_run(task, seed: int, actions: np.ndarray) -> tuple[float, int]:
    """Step the engine as the learning loop does; return its CPU seconds and the trials
    it reset (their episodes ended)."""
    n = actions.shape[1]
    starts = [stream(seq, INITIAL) for seq in trial_seeds(seed, 0, n)]
    resets = 0
    with LockstepEngine(task, n) as engine:
        domain, limit = engine.domain, task.episode_steps
        engine.reset(domain.draw_initial(starts))
        start = time.process_time()
        for row in actions:
            outcome = engine.step(row)
            ended = outcome.terminal | (engine.steps == limit)  # steps: since the reset
            if ended.any():
                rows = ended.nonzero()[0]
                engine.reset_trials(ended, domain.draw_initial([starts[i] for i in rows]))
                resets += len(rows)
        seconds = time.process_time() - start
    return seconds, resets


def as_env_actions(task, env, actions: np.ndarray) -> np.ndarray:
    """Return the action indices ``actions`` as ``env``'s own actions: its ``Discrete``
    ones (offset by its start), or the task's declared values."""
    if task.action_values is None:
        return actions + int(env.single_action_space.start)
    return task.action_values[actions]


def vector_env_run(task, mode: str, actions: np.ndarray, seed: int) -> tuple[float, int]:
    """Step gymnasium's own vector env (``make_vec``'s defaults, its own autoreset) with
    ``actions`` (as the env's actions, made before the clock starts); return its CPU
    seconds (and 0: it resets on its own)."""
    env = gymnasium.make_vec(task.id, actions.shape[1], vectorization_mode=mode)
    try:
        env.reset(seed=seed)
        env_actions = as_env_actions(task, env, actions)
        start = time.process_time()
        for row in env_actions:
            env.step(row)
        seconds = time.process_time() - start
    finally:
        env.close()
    return seconds, 0


def masked_resets_run(
    task, actions: np.ndarray, seed: int, seeded: bool = False
) -> tuple[float, int]:
    """Step the engine's own vector env (SyncVectorEnv, autoreset DISABLED, copy=False)
    with ``actions``, each env whose episode ended reset by gymnasium's masked reset
    (unseeded, or if ``seeded`` from a fresh draw of its trial's INITIAL stream) and
    nothing else; return its CPU seconds (and 0)."""
    from gymnasium.vector import AutoresetMode

    options = {"autoreset_mode": AutoresetMode.DISABLED, "copy": False}
    n = actions.shape[1]
    starts = [stream(seq, INITIAL) for seq in trial_seeds(seed, 0, n)]
    env = gymnasium.make_vec(task.id, n, vectorization_mode="sync", vector_kwargs=options)
    try:
        env.reset(seed=[int(rng.integers(SEED_RANGE)) for rng in starts])
        env_actions = as_env_actions(task, env, actions)
        start = time.process_time()
        for row in env_actions:
            _, _, terminated, truncated, _ = env.step(row)
            ended = terminated | truncated
            if ended.any():
                seeds = [None] * n
                if seeded:
                    for i in ended.nonzero()[0].tolist():
                        seeds[i] = int(starts[i].integers(SEED_RANGE))
                env.reset(seed=seeds, options={"reset_mask": ended})
        seconds = time.process_time() - start
    finally:
        env.close()
    return seconds, 0
