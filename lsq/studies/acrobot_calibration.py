"""Calibration of dm_control's acrobot under our protocol, as for the giant swing.

``python -m lsq.studies.acrobot_calibration [--quick] [--json FILE]`` prints the numbers recorded
in docs/acrobot.md (``--search``: the pumping controller's search instead).

1. Not trivial: uniformly random torques from hanging still rarely bring the tip to the
   target (the fraction of random episodes that reach the target sphere, and that
   succeed: the tip held there for ``success_time``).
2. Possible: the pumping controller (``lsq.acrobot.controller``) brings it there, from
   hanging still and from the suite's random initial states.
3. Learnable?: epsilon-greedy Q-learning (lsq.td, the agent the experiments run) under
   the paper's protocol (1000-step episodes from hanging still, the first random,
   ``episodes`` of them) on several discretisations and epsilons: its learning reward,
   the upper arm's amplitude (mean over the last 10% of episodes, and the largest of any
   learning episode: how close it comes), the fraction of its last 10% of episodes that
   reach the target and that succeed, and its first success (censored at ``episodes``).
   Seeds: ``CALIBRATION_SEED``, disjoint from every experiment's (config/config.yaml:
   2013xxxx).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numpy as np

from lsq import io, seeding
from lsq.acrobot.config import AcrobotTaskConfig
from lsq.acrobot.controller import pump
from lsq.acrobot.discretise import n_states
from lsq.acrobot.domain import initial_positions
from lsq.acrobot.engine import LockstepEngine
from lsq.metrics import EpisodeAccumulator
from lsq.studies.common import random_actions

CALIBRATION_SEED = 20149001
FINAL_FRACTION = 0.1  # the "end of learning", as lsq.analysis.stats: the last 10% of episodes


def _accumulator(engine: LockstepEngine) -> EpisodeAccumulator:
    return EpisodeAccumulator(engine.n_trials, engine.n_actions, **engine.domain.metric_options())


def _episode(engine, policy, initial=None) -> dict[str, np.ndarray]:
    """Run one episode of ``policy(state rows) -> actions``; return its metrics."""
    states = engine.reset(initial)
    acc = _accumulator(engine)
    acc.reset(engine.outcome.angle)
    for _ in range(engine.cfg.episode_steps):
        actions = policy(engine.state)
        out = engine.step(actions)
        acc.update(states, actions, out.rewards, out.angle, None, out.at_target)
        states = out.states.copy()
    return acc.result().as_dict()


def _summary(metrics: list[dict]) -> dict:
    """Return the fractions and means over every (trial, episode) of ``metrics``."""
    merged = {k: np.concatenate([m[k] for m in metrics]) for k in metrics[0]}
    return {
        "episodes": int(len(merged["total_reward"])),
        "reached_fraction": float((merged["first_target_step"] >= 0).mean()),
        "success_fraction": float(merged["success"].mean()),
        "mean_reward": float(merged["total_reward"].mean()),
        "mean_max_amplitude_rad": float(merged["max_amplitude"].mean()),
        "longest_at_target_steps": int(merged["longest_at_target"].max()),
        "stagnant_fraction": float(merged["stagnant"].mean()),
    }


def random_torques(cfg: AcrobotTaskConfig, *, trials: int, episodes: int, threads: int) -> dict:
    """Criterion 1: ``trials`` x ``episodes`` episodes of uniformly random torques."""
    rngs = [seeding.stream(seeding.trial_seed(CALIBRATION_SEED, i), 0) for i in range(trials)]
    with LockstepEngine(cfg, trials, threads=threads) as engine:
        draws = lambda _: random_actions(rngs, engine.n_actions)  # noqa: E731
        return _summary([_episode(engine, draws) for _ in range(episodes)])


def pumping(cfg: AcrobotTaskConfig, *, starts: int, threads: int) -> dict:
    """Criterion 2: the pumping controller from hanging still (deterministic: one episode)
    and from ``starts`` of the suite's random initial states."""
    policy = lambda state: pump(cfg, state)  # noqa: E731
    with LockstepEngine(cfg, 1) as engine:
        hanging = _summary([_episode(engine, policy)])
    rngs = [seeding.stream(seeding.trial_seed(CALIBRATION_SEED, i), 3) for i in range(starts)]
    start_cfg = dataclasses.replace(cfg, initial_state="random")
    with LockstepEngine(cfg, starts, threads=threads) as engine:
        random = _summary([_episode(engine, policy, initial_positions(start_cfg, rngs))])
    return {"hanging": hanging, "random_starts": random}


def q_learning(
    cfg: AcrobotTaskConfig,
    grid: list[dict],
    *,
    trials: int,
    episodes: int,
    threads: int,
) -> list[dict]:
    """Criterion 3: epsilon-greedy Q-learning on each ``grid`` point ({"task": {...},
    "agent": {...}} overrides of the task and of QEpsilonGreedyConfig)."""
    from lsq.td import learn
    from lsq.td.config import QEpsilonGreedyConfig

    rows = []
    seeds = [seeding.trial_seed(CALIBRATION_SEED, i) for i in range(trials)]
    for point in grid:
        task = dataclasses.replace(cfg, episodes=episodes, **point.get("task", {}))
        agent = QEpsilonGreedyConfig(**point.get("agent", {}))
        start = time.perf_counter()
        table = learn.simulate(task, agent, seeds, list(range(trials)), threads=threads).episodes
        seconds = time.perf_counter() - start
        last = table[table["episode"] >= episodes - max(1, round(FINAL_FRACTION * episodes))]
        learning = table[~table["random"]]
        reached = table[table["success"]].groupby("trial")["episode"].min()
        first = reached.reindex(range(trials), fill_value=episodes).to_numpy(dtype=float)
        rows.append(
            {
                **{f"task.{k}": v for k, v in point.get("task", {}).items()},
                **{f"agent.{k}": v for k, v in point.get("agent", {}).items()},
                "states": n_states(task),
                "learning_reward": float(learning["reward"].mean()),
                "random_reward": float(table[table["random"]]["reward"].mean()),
                "final_reward": float(last["reward"].mean()),
                "final_max_amplitude_rad": float(last["max_amplitude"].mean()),
                "learning_max_amplitude_rad": float(learning["max_amplitude"].max()),
                "final_reached_fraction": float((last["first_target_step"] >= 0).mean()),
                "final_success_fraction": float(last["success"].mean()),
                "trials_with_a_success": int((first < episodes).sum()),
                "median_first_success_episode": float(np.median(first)),
                "us_per_trial_step": 1e6 * seconds / (trials * episodes * task.episode_steps),
            }
        )
        print(json.dumps(rows[-1]), flush=True)
    return rows


# Criterion 3's grid: the default (12 x 12 bins), coarser and finer angles, no velocity
# signs, two other epsilons, a larger alpha, and the suite's random start (its protocol).
GRID = [
    {},
    {"task": {"shoulder_bins": 6, "elbow_bins": 6}},
    {"task": {"shoulder_bins": 24, "elbow_bins": 12}},
    {"task": {"velocity_sign": False}},
    {"agent": {"epsilon": 0.05}},
    {"agent": {"epsilon": 0.2}},
    {"agent": {"alpha": 0.3}},
    {"task": {"initial_state": "random"}},
]


def main(argv=None) -> dict:
    """Command line: run the criteria, print them (and write them with ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small versions of every check")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--trials", type=int, default=100, help="random-torque trials")
    parser.add_argument("--episodes", type=int, default=10, help="random-torque episodes")
    parser.add_argument("--starts", type=int, default=100, help="controller's random starts")
    parser.add_argument("--q-trials", type=int, default=10)
    parser.add_argument("--q-episodes", type=int, default=100)
    parser.add_argument("--skip-q", action="store_true", help="skip criterion 3")
    parser.add_argument("--overrides", default="{}", help="task fields as JSON")
    parser.add_argument("--search", action="store_true", help="the controller's search")
    parser.add_argument("--json", help="also write the result to this JSON file")
    args = parser.parse_args(argv)
    cfg = AcrobotTaskConfig(**json.loads(args.overrides))
    if args.search:
        from lsq.acrobot.controller import search

        result = search(cfg)
    else:
        if args.quick:
            args.trials, args.episodes, args.starts = 8, 2, 8
            args.q_trials, args.q_episodes = 2, 3
            cfg = dataclasses.replace(cfg, episode_steps=200, loop_window=100, loop_max_period=50)
        result = {
            "config": dataclasses.asdict(cfg),
            "random_torques": random_torques(
                cfg, trials=args.trials, episodes=args.episodes, threads=args.threads
            ),
            "pumping_controller": pumping(cfg, starts=args.starts, threads=args.threads),
        }
        print(json.dumps(result, indent=2), flush=True)
        if not args.skip_q:
            grid = GRID[:2] if args.quick else GRID
            result["q_learning"] = {
                "trials": args.q_trials,
                "episodes": args.q_episodes,
                "grid": q_learning(
                    cfg, grid, trials=args.q_trials, episodes=args.q_episodes, threads=args.threads
                ),
            }
    text = json.dumps(result, indent=2)
    if args.json:
        io.write_text(args.json, text + "\n")
    return result


if __name__ == "__main__":
    main()
