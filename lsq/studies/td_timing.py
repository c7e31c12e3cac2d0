"""Per-step cost of each LS-Q / UCB-Q reconstruction beside the published-default LS-Q.

    python -m lsq.studies.td_timing [--trials 50] [--steps 2000] [--repeats 5]

Times the agent alone (``act`` then ``update``, as lsq.td.learn calls them), on the giant
swing's table sizes (216 states, 9 actions) with random states and rewards, every
variant in turn within each repeat (side by side, so the machine's load affects all
alike); prints the best time per trial-step and the ratio to ``ls_q`` (global
normalisation).  The physics is not included: lsq.bench swing measures it (about 50 us
per trial-step at 50 trials, docs/performance.md), so these numbers add to it.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from lsq.studies.td_sanity import VARIANTS
from lsq.td.agents import make_agent
from lsq.td.config import LSQConfig, QEpsilonGreedyConfig, UCBQConfig

N_STATES, N_ACTIONS = 216, 9

CONFIGS = {
    "ls_q": LSQConfig(),
    "q_egreedy": QEpsilonGreedyConfig(),
    "ucb_q": UCBQConfig(),
    **VARIANTS,
}


def seconds_per_trial_step(cfg, trials: int, steps: int, seed: int = 0) -> float:
    """Return the wall time of ``steps`` act + update calls, per trial and step."""
    rng = np.random.default_rng(seed)
    states = rng.integers(N_STATES, size=(steps + 1, trials))
    rewards = rng.random((steps, trials))
    rngs = [np.random.default_rng([seed, i]) for i in range(trials)]
    agent = make_agent(cfg, trials, N_STATES, N_ACTIONS, (0.0, 1.0), rngs)
    start = time.perf_counter()
    for t in range(steps):
        a = agent.act(states[t])
        agent.update(states[t], a, rewards[t], states[t + 1])
    return (time.perf_counter() - start) / (steps * trials)


def main(argv: list[str] | None = None) -> None:
    """Command line: print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=50)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    best = {name: np.inf for name in CONFIGS}
    for _ in range(args.repeats):
        for name, cfg in CONFIGS.items():
            best[name] = min(best[name], seconds_per_trial_step(cfg, args.trials, args.steps))
    print(f"agent cost per trial-step, {args.trials} trials, best of {args.repeats}:")
    for name, seconds in best.items():
        print(f"{name:<28} {seconds * 1e6:6.2f} us  x{seconds / best['ls_q']:.2f}")


if __name__ == "__main__":
    main()
