"""Calibration of the giant-swing model: docs/giant_swing.md's criteria 1-3 and a quick check of 4.

``python -m lsq.studies.swing_calibration`` prints the numbers recorded in docs/giant_swing.md;
``--quick`` runs small versions (what tests/test_swing_calibration.py runs).

1. Stable: random actions for ``trials`` seeds x ``steps`` control steps raise no
   SimulationDiverged (NaN, huge value or MuJoCo warning) and the mechanical energy stays
   bounded (reported as a multiple of the energy of standing on the bar, straight up).
2. Not trivial: uniformly random actions make no full rotation in >= 90% of episodes.
3. Possible: the reference PumpingController rotates within 30 s from rest and keeps on.
4. (Prototype) tabular epsilon-greedy Q-learning rotates in some fraction of trials.
5. Learned by the baseline: under the paper's protocol (1000-step episodes from hanging
   still, the first random, 100 episodes) epsilon-greedy Q-learning (lsq.td, the agent
   the experiments run) ends in a sustained giant swing (``giant_swing_at_end``,
   lsq.analysis.stats) in >= 60% of >= 20 trials, and not trivially: the median
   ``first_giant_swing_episode`` is >= 5.  ``--trials`` reads an experiment's own trials
   of that agent (the DAG: the main experiment's ``calibration_agent`` condition, its
   per-trial summaries in ``results/stats/{experiment}/trials.csv``;
   ``learned_from_trials``), refusing a seed the calibration search ran
   (``SEARCH_SEEDS``).  Without it the command simulates them (``learnability``) on the
   calibration's own TUNING_SEED, disjoint from every experiment's seed
   (config/config.yaml: 2013xxxx), on trials LEARNING_FIRST_TRIAL .. (the calibration
   search's fifth pass picked the default on trials 0-49 of this seed, so the command
   checks it on trials none of the search ran).
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np
import pandas as pd

from lsq import seeding
from lsq.metrics import EpisodeAccumulator
from lsq.studies.common import agent_streams, plain, random_actions, random_episodes, wilson
from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.controller import REFERENCE_TABLES, PumpingController
from lsq.swing.engine import LockstepEngine, SimulationDiverged, build_model

# Criterion 5's seed, not an experiment's.  The calibration search
# (lsq.studies.swing_search) runs SEARCH_SEED and, in its fifth pass, trials 0-49 of this one
# too (docs/giant_swing.md); the command starts at LEARNING_FIRST_TRIAL, so the default is
# checked on trials it was not picked on.
TUNING_SEED = 20121201
LEARNING_FIRST_TRIAL = 50
# Every seed the calibration search ran (lsq.studies.swing_search: SEARCH_SEED, its tuning
# replica's SEARCH_TUNING_SEED, the fifth pass's criterion_5_seeds, TUNING_SEED among them;
# tests/test_swing_calibration.py checks this against that module and docs/data's specs).
# Criterion 5 read from an experiment's trials refuses trials of any of them.
SEARCH_SEEDS = (20121211, 20121212, TUNING_SEED)
LEARNED_AT_END = 0.6  # criterion 5: fraction of trials in a giant swing at the end
MIN_FIRST_GIANT_SWING = 5  # criterion 5: median first giant-swing episode, at least
MIN_LEARNING_TRIALS = 20  # criterion 5 is judged on at least this many trials
# ... and run on this many: at 20 the standard error of giant_swing_at_end near the 0.6
# target is 0.11, so 10 and 12.5 ms gave 0.75 and 0.55 on one seed (docs/giant_swing.md)
LEARNING_TRIALS = 50
PAPER_EPISODES = 100  # criterion 5's protocol: 100 episodes of 1000 steps (docs)
# Criterion 5's baseline: epsilon-greedy Q-learning with the parameters the calibration
# search tuned for the default domain on its own seeds (SEARCH_SEED; docs/giant_swing.md,
# third pass); the rest are QEpsilonGreedyConfig's defaults.  ``--agent`` replaces them.
CRITERION_5_AGENT = {"epsilon": 0.1, "alpha": 0.1, "gamma": 0.95}


def mechanical_energy(cfg: GiantSwingTaskConfig, states: np.ndarray) -> np.ndarray:
    """Return the potential + kinetic energy (J) of MuJoCo state rows, 0 = hanging still."""
    model = build_model(cfg)
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    data = mujoco.MjData(model)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    energy = np.empty(len(states))
    mujoco.mj_resetData(model, data)
    mujoco.mj_forward(model, data)
    rest = data.energy.sum()
    for i, row in enumerate(states):
        mujoco.mj_setState(model, data, row, spec)
        mujoco.mj_forward(model, data)
        energy[i] = data.energy.sum() - rest
    return energy


def upright_energy(cfg: GiantSwingTaskConfig) -> float:
    """Return the potential energy (J) of standing straight up on the bar, above hanging."""
    g = 9.81
    la, lt, ll = cfg.arm_length, cfg.torso_length, cfg.leg_length
    heights = (la / 2, la + lt / 2, la + lt + ll / 2)  # capsule centres, uniform links
    masses = (cfg.arm_mass, cfg.torso_mass, cfg.leg_mass)
    return float(sum(2 * g * m * h for m, h in zip(masses, heights, strict=True)))


def check_stability(
    cfg: GiantSwingTaskConfig,
    *,
    trials: int = 100,
    steps: int = 10_000,
    seed: int = 0,
    threads: int = 2,
    energy_every: int = 100,
) -> dict:
    """Criterion 1: random actions for ``trials`` x ``steps``; return divergence and energy."""
    rngs = agent_streams(seed, trials)
    start = time.perf_counter()
    samples = []
    max_speed = 0.0
    diverged = None
    with LockstepEngine(cfg, trials, threads=threads) as engine:
        engine.reset()
        try:
            for t in range(steps):
                engine.step(random_actions(rngs, engine.n_actions))
                if (t + 1) % energy_every == 0:
                    samples.append(engine.physics_state())
                    max_speed = max(max_speed, float(np.abs(engine.state[:, 4:]).max()))
        except SimulationDiverged as error:
            diverged = str(error)
    energy = mechanical_energy(cfg, np.concatenate(samples)) if samples else np.zeros(1)
    bound = upright_energy(cfg)
    return {
        "trials": trials,
        "steps": steps,
        "diverged": diverged,
        "max_energy_J": float(energy.max()),
        "upright_energy_J": bound,
        "max_energy_over_upright": float(energy.max() / bound),
        "max_abs_velocity": max_speed,
        "wall_s": time.perf_counter() - start,
    }


def random_rotation_fraction(
    cfg: GiantSwingTaskConfig,
    *,
    trials: int = 100,
    episodes: int = 1,
    seed: int = 0,
    threads: int = 2,
) -> dict:
    """Criterion 2: the fraction of random-action episodes (from rest) with no full rotation."""
    rotated, amplitude = random_episodes(
        cfg, trials=trials, episodes=episodes, seed=seed, threads=threads
    )
    return {
        "episodes": int(rotated.size),
        "no_rotation_fraction": float(1.0 - rotated.mean()),
        "median_max_amplitude_deg": float(np.median(amplitude)),
    }


def controller_check(cfg: GiantSwingTaskConfig, *, seconds: float = 30.0) -> dict:
    """Criterion 3: run the PumpingController from rest with each of the reference tables
    (``REFERENCE_TABLES``, each picked by enumeration on one domain); return when and how
    often the first sustained one (else the last) rotates, and its name."""
    for name, postures in REFERENCE_TABLES.items():
        result = {**_controller_run(cfg, postures, seconds), "table": name}
        if result["sustained"]:
            break
    return result


def _controller_run(cfg: GiantSwingTaskConfig, postures, seconds: float) -> dict:
    steps = round(seconds / cfg.control_period)
    controller = PumpingController(cfg, postures)
    with LockstepEngine(cfg, 1) as engine:
        engine.reset()
        acc = EpisodeAccumulator(1, engine.n_actions, window=2, max_period=1)
        angle, velocity = np.zeros(1), np.zeros(1)
        rotations = np.zeros(steps, dtype=np.int64)
        for t in range(steps):
            actions = controller.act(angle, velocity)
            out = engine.step(actions)
            acc.update(out.states, actions, out.rewards, out.bar_angle)
            angle, velocity = out.bar_angle.copy(), out.bar_velocity.copy()
            rotations[t] = acc.result().rotations[0]
    first = int(np.argmax(rotations > 0)) if rotations[-1] > 0 else -1
    last_third = rotations[-1] - rotations[-(steps // 3)]
    return {
        "seconds": seconds,
        "first_rotation_s": (first + 1) * cfg.control_period if first >= 0 else None,
        "rotations": int(rotations[-1]),
        "rotations_last_third": int(last_third),
        "sustained": bool(last_third >= 3),
    }


def quick_q_learning_check(
    cfg: GiantSwingTaskConfig,
    *,
    trials: int = 20,
    episodes: int = 150,
    epsilon: float = 0.1,
    alpha: float = 0.1,
    gamma: float = 0.9,
    seed: int = 0,
    threads: int = 2,
) -> dict:
    """Prototype of criterion 4: inline vectorised epsilon-greedy Q-learning on the engine.

    The first ``cfg.random_episodes`` episodes act uniformly at random (and learn); the
    robot is put back hanging still every episode.  One Generator drives the whole chunk
    (a prototype, not chunk-invariant like the real agents).  Returns the fraction of
    trials that have rotated by each episode, each trial's first rotating episode (-1 if
    none), the mean total reward per episode and the wall time.
    """
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    with LockstepEngine(cfg, trials, threads=threads) as engine:
        S, A = engine.n_states, engine.n_actions
        Q = np.zeros((trials, S, A))
        rows = np.arange(trials)
        acc = EpisodeAccumulator(trials, A)
        first = np.full(trials, -1)
        rotated_by = np.zeros(episodes)
        mean_reward = np.zeros(episodes)
        rotations = np.zeros((episodes, trials), dtype=np.int64)
        for episode in range(episodes):
            s = engine.reset()
            acc.reset()
            explore_all = episode < cfg.random_episodes
            for _ in range(cfg.episode_steps):
                q = Q[rows, s]
                best = q == q.max(axis=1, keepdims=True)
                greedy = np.argmax(best * rng.random((trials, A)), axis=1)  # random tie-break
                explore = explore_all | (rng.random(trials) < epsilon)
                a = np.where(explore, rng.integers(A, size=trials), greedy)
                out = engine.step(a)
                r, s_next = out.rewards, out.states
                target = r + gamma * Q[rows, s_next].max(axis=1)
                Q[rows, s, a] += alpha * (target - Q[rows, s, a])
                acc.update(s, a, r, out.bar_angle)
                s = s_next.copy()
            metrics = acc.result()
            rotations[episode] = metrics.rotations
            first[(first < 0) & (metrics.rotations > 0)] = episode
            rotated_by[episode] = np.mean(first >= 0)
            mean_reward[episode] = metrics.total_reward.mean()
    return {
        "trials": trials,
        "episodes": episodes,
        "rotated_fraction": float(rotated_by[-1]),
        "rotated_fraction_by_episode": rotated_by.tolist(),
        "first_rotation_episode": first.tolist(),
        "mean_reward_by_episode": mean_reward.tolist(),
        "rotating_fraction_last_10_episodes": float((rotations[-10:] > 0).mean()),
        "wall_s": time.perf_counter() - start,
    }


def learnability(
    cfg: GiantSwingTaskConfig,
    *,
    agent=None,
    trials: int = 20,
    episodes: int | None = None,
    episode_steps: int = 1000,
    final_fraction: float = 0.1,
    seed: int = TUNING_SEED,
    first_trial: int = 0,
    threads: int = 1,
) -> dict:
    """Criterion 5: epsilon-greedy Q-learning (``agent``, default CRITERION_5_AGENT's)
    for ``episodes`` (default PAPER_EPISODES) of ``episode_steps`` from hanging still, the
    first random (the paper's protocol, whatever ``cfg``'s);
    return giant_swing_at_end, the median first_giant_swing_episode (censored at
    ``episodes``), passed, and the share of giant-swing and of rotating episodes and the
    reward in the last ``final_fraction`` of episodes, the wall time.  Trials
    ``first_trial`` .. ``first_trial + trials - 1`` of ``seed``.
    """
    from dataclasses import replace

    from lsq.analysis import stats
    from lsq.td.config import QEpsilonGreedyConfig
    from lsq.td.learn import run_chunk

    agent = agent or QEpsilonGreedyConfig(**CRITERION_5_AGENT)
    # the paper's protocol, whatever the experiment's (e.g. a sensitivity sweep's 40 episodes)
    task = replace(
        cfg,
        episodes=episodes or PAPER_EPISODES,
        episode_steps=episode_steps,
        random_episodes=1,
        greedy_evaluations=0,
    )
    start = time.perf_counter()
    ids = list(range(first_trial, first_trial + trials))
    table = run_chunk(task, agent, seeding.trial_seeds(seed, first_trial, trials), ids,
                      threads=threads)  # fmt: skip
    wall = time.perf_counter() - start
    at_end = stats.giant_swing_at_end(stats.FINAL_FRACTION)(table)
    first = stats.first_giant_swing_episode(table)
    last = table[table["episode"] >= task.episodes - max(1, round(final_fraction * task.episodes))]
    result = {
        "trials": trials,
        "episodes": task.episodes,
        "seed": seed,
        "first_trial": first_trial,
        "agent": _agent_fields(agent),
        "giant_swing_at_end": float(at_end.mean()),
        "giant_swing_at_end_ci": wilson(int(at_end.sum()), trials),
        "giant_swing_at_end_per_trial": at_end.astype(float).tolist(),
        "median_first_giant_swing_episode": float(np.median(first)),
        "first_giant_swing_episode_per_trial": first.astype(float).tolist(),
        "giant_swing_episodes_at_end": float(last["giant_swing"].mean()),
        "rotating_episodes_at_end": float((last["rotations"] > 0).mean()),
        "final_reward": float(last["reward"].mean()),
        "final_reward_per_trial": last.groupby("trial")["reward"].mean().round(3).tolist(),
        "wall_s": wall,
    }
    result["passed"] = learned(
        result["giant_swing_at_end"], result["median_first_giant_swing_episode"], trials
    )
    curve = table.groupby("episode")["giant_swing"].mean()
    result["giant_swing_by_episode"] = pd.Series(curve).round(4).tolist()
    return result


def learned_from_trials(
    trials: pd.DataFrame,
    condition: str,
    *,
    episodes: int,
    seed: int,
    experiment: str,
    agent=None,
) -> dict:
    """Criterion 5 from an experiment's own trials: ``trials`` holds its per-trial summaries
    (lsq.analysis.stats's ``trials.csv``: ``giant_swing_at_end``, ``first_giant_swing_episode``),
    of which the rows of ``condition`` are judged (``episodes`` per trial, on ``seed``).

    Returns what ``learnability`` returns of the per-trial numbers, with ``experiment``
    and ``condition`` naming where they come from; ValueError if ``seed`` is one the
    calibration search ran (``SEARCH_SEEDS``), if ``condition`` has no trials, or if its
    trials lack the giant-swing summaries or span several problems.
    """
    if seed in SEARCH_SEEDS:
        raise ValueError(
            f"seed={seed}: the calibration search ran it ({', '.join(map(str, SEARCH_SEEDS))}); "
            "criterion 5 is judged on trials no search ran"
        )
    rows = trials[trials["condition"] == condition]
    if rows.empty:
        raise ValueError(
            f"condition={condition!r} has no trials (conditions: "
            f"{sorted(trials['condition'].unique())})"
        )
    if "problem" in rows and rows["problem"].nunique() > 1:
        raise ValueError(
            f"condition={condition!r} has trials of several problems "
            f"{sorted(rows['problem'].unique())}; criterion 5 judges one task"
        )
    columns = ["giant_swing_at_end", "first_giant_swing_episode"]
    missing = [c for c in columns if c not in rows or rows[c].isna().any()]
    if missing:
        raise ValueError(f"condition={condition!r}: its trials lack {missing}")
    rows = rows.sort_values("trial")
    at_end = rows["giant_swing_at_end"].to_numpy(dtype=float)
    first = rows["first_giant_swing_episode"].to_numpy(dtype=float)
    n = len(rows)
    result = {
        "experiment": experiment,
        "condition": condition,
        "trials": n,
        "episodes": episodes,
        "seed": seed,
        "first_trial": int(rows["trial"].min()),
        "agent": _agent_fields(agent),
        "giant_swing_at_end": float(at_end.mean()),
        "giant_swing_at_end_ci": wilson(int(at_end.sum()), n),
        "giant_swing_at_end_per_trial": at_end.tolist(),
        "median_first_giant_swing_episode": float(np.median(first)),
        "first_giant_swing_episode_per_trial": first.tolist(),
    }
    result["passed"] = learned(
        result["giant_swing_at_end"], result["median_first_giant_swing_episode"], n
    )
    return result


def _agent_fields(agent) -> dict | None:
    """Return the epsilon-greedy agent's fields the report names, or None."""
    if agent is None:
        return None
    return {k: getattr(agent, k) for k in ("name", "alpha", "gamma", "epsilon")}


def learned(
    giant_swing_at_end: float, median_first_giant_swing_episode: float, trials: int
) -> bool:
    """Return criterion 5's verdict: the fraction of trials ending in a giant swing reaches
    LEARNED_AT_END, not trivially (median first giant-swing episode >= MIN_FIRST_GIANT_SWING),
    on at least MIN_LEARNING_TRIALS trials."""
    return bool(
        giant_swing_at_end >= LEARNED_AT_END
        and median_first_giant_swing_episode >= MIN_FIRST_GIANT_SWING
        and trials >= MIN_LEARNING_TRIALS
    )


def main(argv=None) -> None:
    """Print the calibration numbers (full sizes unless --quick)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small versions of every check")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument(
        "--stability-seeds", type=int, default=100, help="seeds of criterion 1 (default 100)"
    )
    parser.add_argument("--q-trials", type=int, default=20)
    parser.add_argument("--q-episodes", type=int, default=150)
    parser.add_argument("--skip-q", action="store_true", help="skip the Q-learning prototype")
    parser.add_argument(
        "--skip-learnable", action="store_true", help="skip criterion 5 (minutes of CPU)"
    )
    parser.add_argument(
        "--learn-trials", type=int, default=LEARNING_TRIALS, help="trials of criterion 5"
    )
    parser.add_argument(
        "--learn-first",
        type=int,
        default=LEARNING_FIRST_TRIAL,
        help=f"criterion 5's first trial of TUNING_SEED (default {LEARNING_FIRST_TRIAL}: "
        "trials the calibration search did not run)",
    )
    parser.add_argument(
        "--trials",
        help="criterion 5 from these per-trial summaries (lsq.analysis.stats's trials.csv) of an "
        "experiment's trials, not simulated; with --experiment, --condition and --seed",
    )
    parser.add_argument("--experiment", help="with --trials: the experiment they are of")
    parser.add_argument("--condition", help="with --trials: the condition judged")
    parser.add_argument("--seed", type=int, help="with --trials: the experiment's seed")
    parser.add_argument(
        "--overrides",
        help="a JSON list of a trial's Hydra overrides (as python -m lsq.run.trial takes them): "
        "calibrate its task instead of the defaults",
    )
    parser.add_argument(
        "--agent",
        help="criterion 5's epsilon-greedy parameters as JSON, e.g. '{\"epsilon\": 0.1}' "
        "(default: CRITERION_5_AGENT, the calibration search's)",
    )
    parser.add_argument("--json", help="also write criteria 1-3 and 5 to this JSON file")
    args = parser.parse_args(argv)
    from lsq.td.config import QEpsilonGreedyConfig

    try:  # before anything runs
        agent = QEpsilonGreedyConfig(**{**CRITERION_5_AGENT, **json.loads(args.agent or "{}")})
    except (ValueError, TypeError) as error:
        parser.error(f"--agent {args.agent!r}: {error}")
    cfg = GiantSwingTaskConfig()
    if args.overrides:
        from lsq.run import config as lsq_config

        lsq_config.register()
        with lsq_config.composer() as compose:
            task = lsq_config.to_trial(compose(json.loads(args.overrides))).task
        if not isinstance(task, GiantSwingTaskConfig):
            parser.error(f"--overrides: task {task.name!r} is not the giant swing")
        cfg = task
    learnable = _learned_from_args(parser, args, cfg, agent)  # before anything runs
    small = args.quick
    print("config:", cfg)
    stability = check_stability(
        cfg,
        trials=4 if small else args.stability_seeds,
        steps=500 if small else 10_000,
        threads=args.threads,
    )
    print("1 stability:", stability)
    randomness = random_rotation_fraction(
        cfg, trials=10 if small else 100, episodes=1 if small else 2, threads=args.threads
    )
    print("2 random actions:", randomness)
    controller = controller_check(cfg)
    print("3 controller:", controller)
    if learnable is not None:
        print(f"5 learned, from {args.experiment}'s {args.condition} trials:", learnable)
    elif not args.skip_learnable:
        learnable = learnability(
            cfg,
            agent=agent,
            trials=3 if small else args.learn_trials,
            episodes=3 if small else None,
            episode_steps=100 if small else 1000,
            first_trial=args.learn_first,
            threads=args.threads,
        )
        print("5 learned by epsilon-greedy Q-learning:", learnable)
    if args.json:
        from lsq.io import write_text

        results = {
            "stability": stability,
            "random_actions": randomness,
            "controller": controller,
            "criteria": criteria(stability, randomness, controller, learnable),
        }
        write_text(args.json, json.dumps(results, indent=2, default=plain))
    if not args.skip_q:
        q = quick_q_learning_check(
            cfg,
            trials=4 if small else args.q_trials,
            episodes=3 if small else args.q_episodes,
            threads=args.threads,
        )
        curve = q.pop("rotated_fraction_by_episode")
        reward = q.pop("mean_reward_by_episode")
        print("4 quick Q-learning:", q)
        marks = sorted({0, len(curve) // 4, len(curve) // 2, 3 * len(curve) // 4, len(curve) - 1})
        for e in marks:
            print(f"   episode {e + 1}: rotated {curve[e]:.2f}, mean reward {reward[e]:.1f}")


def _learned_from_args(
    parser: argparse.ArgumentParser, args, cfg: GiantSwingTaskConfig, agent
) -> dict | None:
    """Return criterion 5 from ``--trials`` (``learned_from_trials``, ``cfg.episodes`` per
    trial), None without it; a missing companion option or a ValueError of
    ``learned_from_trials`` stops the command, naming it."""
    if args.trials is None:
        return None
    for key in ("experiment", "condition", "seed"):
        if getattr(args, key) is None:
            parser.error(f"--trials needs --{key}")
    if args.skip_learnable:
        parser.error("--trials and --skip-learnable exclude each other")
    try:
        return learned_from_trials(
            pd.read_csv(args.trials), args.condition, episodes=cfg.episodes, seed=args.seed,
            experiment=args.experiment, agent=agent,
        )  # fmt: skip
    except (OSError, ValueError) as error:
        parser.error(f"--trials {args.trials}: {error}")


def criteria(stability: dict, randomness: dict, controller: dict, learnable: dict | None) -> dict:
    """Return each criterion's verdict (1-3, 5; 4 is judged in the report from the run's
    trials); ``learnable`` None: criterion 5 not run (``passed`` None)."""
    passed_1 = stability["diverged"] is None and stability["max_energy_over_upright"] < 10
    out = {
        "stable": {"passed": bool(passed_1)},
        "not_trivial": {
            "no_rotation_fraction": randomness["no_rotation_fraction"],
            "passed": bool(randomness["no_rotation_fraction"] >= 0.9),
        },
        "possible": {
            "first_rotation_s": controller["first_rotation_s"],
            "passed": bool(
                controller["first_rotation_s"] is not None
                and controller["first_rotation_s"] <= 30
                and controller["sustained"]
            ),
        },
    }
    keys = (
        "trials", "episodes", "seed", "first_trial", "agent", "giant_swing_at_end",
        "giant_swing_at_end_ci", "median_first_giant_swing_episode",
    )  # fmt: skip
    # read from an experiment's trials: which experiment and condition (lsq.report.html names them)
    source = [k for k in ("experiment", "condition") if learnable and k in learnable]
    out["learnable"] = (
        {"passed": None}
        if learnable is None
        else {**{k: learnable[k] for k in (*keys, *source)}, "passed": learnable["passed"]}
    )
    return out


if __name__ == "__main__":
    main()
