"""Sanity problems with known answers for the tabular TD agents (issue 11, part 2).

Three small tabular tasks whose optimal policies are known (computed exactly here by
value iteration on the task's model), on which every agent configuration that an
experiment runs must reach the optimal policy within a budget fixed beforehand, or be
reported as failing:

- ``bandit_low``: a 2-armed Bernoulli bandit with both arms below 1/2, (0.25, 0.05), the
  corner of the bandit grid where LS loses to UCB1-Tuned.  One state; every pull ends
  in a terminal state (Q = 0), so it is a bandit whatever the agent's gamma.
- ``chain``: five states in a row (Strens 2000's chain, made deterministic).  "forward"
  moves one state right, reward 0, and at the last state stays there with reward 1;
  "back" returns to the first state with reward 0.2.  The optimum is forward everywhere,
  which needs four rewardless steps first: a delayed reward against an immediate one.
- ``gridworld``: 3 x 3 cells, start in one corner, the goal (reward 1, then the episode
  ends and the robot restarts) in the opposite one; each move goes where intended with
  probability 0.8 and to either side with 0.1 each; walls keep it in place.

Protocol: each trial learns for ``budget`` steps from the start state (after a terminal
transition, the next step starts from the start state again; the update bootstraps from
the terminal state's Q = 0), with the agent's own exploration.  Then its policy is read
off with exploration off (``agent.greedy`` in every state; LS-Q and UCB-Q's own rule),
and the trial succeeds if that policy's value from the start state, solved exactly from
the model, is optimal up to ``EPSILON`` = 1% of the way from the uniformly random
policy's value to the optimum (the gridworld has actions whose values differ by 1e-4, a
difference no learner can or need resolve; every real mistake costs far more than 1%).
A configuration passes a task if at least ``PASS_FRACTION`` of ``TRIALS`` trials succeed.

The budget, fixed from first principles before any agent was run on these tasks: the
number of steps after which a uniformly random policy is expected to have taken the
optimal action of every state the optimal policy visits at least ``VISITS`` = 100 times
(rounded up to a hundred steps).  100 visits: the default learning rate alpha = 0.1
forgets with a time constant of 1/alpha = 10 visits, so this is ten such windows, and a
Bernoulli mean from 100 samples has a standard error of at most 0.05 (a quarter of the
bandit's gap of 0.2).  It gives 200 steps for the bandit, 3200 for the chain and
the gridworld's value in ``TASKS`` (``budget``).  An agent that explores no worse than
uniformly sees its optimal actions that often; one that explores less must have found
them by then.

    python -m lsq.studies.td_sanity --json results/sanity.json   # every configuration x task

The configurations are every condition of ``config/config.yaml``'s giant-swing
experiments (composed with Hydra exactly as its trials are) and ``VARIANTS``, the
reconstructions of docs/ls_q.md that no experiment runs yet.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from dataclasses import asdict, dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import yaml

from lsq.seeding import AGENT, EVALUATION, TASK, stream, trial_seeds
from lsq.td.agents import UNIFORM_BLOCK, UniformBlocks, make_agent, shared_options
from lsq.td.config import LSQConfig, QLearningConfig, UCBQConfig

TRIALS = 100
PASS_FRACTION = 0.9
VISITS = 100
EPSILON = 0.01  # of V*(start) - V_uniform(start): the slack of "optimal"
ACTION_TOLERANCE = 1e-3  # Q* gaps below this are ties (the gridworld's 1e-4 ones)
SEED = 20261214
REWARD_BOUNDS = (0.0, 1.0)
CONFIG = Path(__file__).resolve().parents[2] / "config" / "config.yaml"


@dataclass(frozen=True)
class Task:
    """A finite MDP with rewards in [0, 1] as outcome tables over its (s, a).

    ``prob[s, a, k]``, ``next_state[s, a, k]`` and ``reward[s, a, k]``: outcome k of taking
    a in s (probabilities summing to 1 over k).  Next state ``n_states`` is the terminal
    state: its Q stays 0, and the next step starts from ``start`` again.
    """

    name: str
    description: str
    prob: np.ndarray
    next_state: np.ndarray
    reward: np.ndarray
    start: int = 0

    @property
    def n_states(self) -> int:
        """Return the number of non-terminal states."""
        return self.prob.shape[0]

    @property
    def n_actions(self) -> int:
        """Return the number of actions."""
        return self.prob.shape[1]

    @property
    def terminal(self) -> int:
        """Return the index of the terminal state."""
        return self.n_states

    def transitions(self) -> tuple[np.ndarray, np.ndarray]:
        """Return P[s, a, s'] over the non-terminal s' and the expected reward R[s, a]."""
        P = np.zeros((self.n_states, self.n_actions, self.n_states + 1))
        s, a, _ = np.indices(self.prob.shape)
        np.add.at(P, (s, a, self.next_state), self.prob)
        return P[:, :, : self.n_states], (self.prob * self.reward).sum(axis=2)

    def optimal_q(self, gamma: float, sweeps: int = 100_000) -> np.ndarray:
        """Return Q*[s, a] by value iteration (to 1e-13)."""
        P, R = self.transitions()
        V = np.zeros(self.n_states)
        for _ in range(sweeps):
            Q = R + gamma * P @ V
            V_new = Q.max(axis=1)
            if np.max(np.abs(V_new - V)) < 1e-13:
                return R + gamma * P @ V_new
            V = V_new
        raise RuntimeError(f"value iteration did not converge on {self.name}")

    def policy_values(self, policy: np.ndarray, gamma: np.ndarray) -> np.ndarray:
        """Return V^pi [trials, states] of deterministic policies ``policy`` [trials, states]
        (discounts ``gamma`` [trials]), solving (I - gamma P_pi) V = R_pi exactly."""
        P, R = self.transitions()
        states = np.arange(self.n_states)
        P_pi, R_pi = P[states, policy], R[states, policy]  # [trials, s, s'], [trials, s]
        A = np.eye(self.n_states) - gamma[:, None, None] * P_pi
        return np.linalg.solve(A, R_pi[:, :, None])[:, :, 0]

    def uniform_visit_rates(self) -> np.ndarray:
        """Return the long-run fraction of steps at each state under the uniformly random
        policy (terminal transitions restart at ``start``), shape [states]."""
        P, _ = self.transitions()
        M = P.mean(axis=1)  # [s, s'] under the uniform policy
        M[:, self.start] += 1.0 - M.sum(axis=1)  # the rest went terminal: restart
        # The stationary distribution: pi M = pi, sum pi = 1.
        A = np.vstack([M.T - np.eye(self.n_states), np.ones(self.n_states)])
        b = np.zeros(self.n_states + 1)
        b[-1] = 1.0
        return np.linalg.lstsq(A, b, rcond=None)[0]

    def optimal_support(self, gamma: float) -> np.ndarray:
        """Return the states the optimal policy visits from the start (bool [states])."""
        P, _ = self.transitions()
        Q = self.optimal_q(gamma)
        best = np.argmax(Q, axis=1)
        step = P[np.arange(self.n_states), best] > 0
        reached = np.zeros(self.n_states, dtype=bool)
        reached[self.start] = True
        while True:
            grown = reached | step[reached].any(axis=0)
            if (grown == reached).all():
                return reached
            reached = grown

    @cached_property
    def budget(self) -> int:
        """Return the step budget: VISITS expected uniform-policy visits of the rarest
        optimal (state, action), rounded up to a hundred steps (module docstring)."""
        support = self.optimal_support(BUDGET_GAMMA)
        rate = self.uniform_visit_rates()[support].min() / self.n_actions
        return int(np.ceil(VISITS / rate / 100.0 - 1e-9) * 100)

    def uniform_value(self, gamma: float) -> float:
        """Return the uniformly random policy's value from the start state."""
        P, R = self.transitions()
        A = np.eye(self.n_states) - gamma * P.mean(axis=1)
        return float(np.linalg.solve(A, R.mean(axis=1))[self.start])


# The discount at which the budget's support is computed: the experiments' default (the
# optimal policy of the bandit and the chain visits every state at any gamma, and the
# gridworld's at 0.8, 0.9 and 0.95; tests/test_sanity.py checks it).
BUDGET_GAMMA = 0.9


def outcome_tables(outcomes: list[list[list[tuple[float, int, float]]]]) -> tuple:
    """Return (prob, next_state, reward) arrays from outcomes[s][a] = [(p, s', r), ...],
    padded with zero-probability outcomes."""
    n_states, n_actions = len(outcomes), len(outcomes[0])
    K = max(len(o) for row in outcomes for o in row)
    prob = np.zeros((n_states, n_actions, K))
    nxt = np.zeros((n_states, n_actions, K), dtype=np.int64)
    rew = np.zeros((n_states, n_actions, K))
    for s, row in enumerate(outcomes):
        for a, cell in enumerate(row):
            for k, (p, s_next, r) in enumerate(cell):
                prob[s, a, k], nxt[s, a, k], rew[s, a, k] = p, s_next, r
            nxt[s, a, len(cell) :] = cell[-1][1]
    return prob, nxt, rew


def bandit_low(probs: tuple[float, float] = (0.25, 0.05)) -> Task:
    """Return the one-state Bernoulli bandit; every pull ends in the terminal state (1)."""
    outcomes = [[[(p, 1, 1.0), (1 - p, 1, 0.0)] for p in probs]]
    return Task("bandit_low", f"2-armed Bernoulli bandit {probs}", *outcome_tables(outcomes))


def chain(length: int = 5, back_reward: float = 0.2) -> Task:
    """Return the deterministic chain: action 0 forward (reward 1 only at the end, where it
    stays), action 1 back to state 0 (reward ``back_reward``)."""
    outcomes = []
    for s in range(length):
        last = s == length - 1
        forward = [(1.0, s if last else s + 1, 1.0 if last else 0.0)]
        outcomes.append([forward, [(1.0, 0, back_reward)]])
    description = f"{length}-state chain: forward 0 until reward 1 at the end, back {back_reward}"
    return Task("chain", description, *outcome_tables(outcomes))


def gridworld(size: int = 3, slip: float = 0.2) -> Task:
    """Return the size x size gridworld: start (0, 0), goal (size-1, size-1) worth 1 and
    terminal; actions up, down, left, right; the move slips to each side with slip / 2."""
    moves = [(1, 0), (-1, 0), (0, -1), (0, 1)]  # (row, column): up, down, left, right
    sides = {0: (2, 3), 1: (2, 3), 2: (0, 1), 3: (0, 1)}
    goal = size * size - 1
    terminal = goal  # the goal cell itself is never acted in: index it as terminal
    cells = [(r, c) for r in range(size) for c in range(size) if r * size + c != goal]

    def land(r: int, c: int, move: int) -> tuple[int, float]:
        dr, dc = moves[move]
        r2, c2 = min(max(r + dr, 0), size - 1), min(max(c + dc, 0), size - 1)
        index = r2 * size + c2
        return (terminal, 1.0) if index == goal else (index, 0.0)

    outcomes = []
    for r, c in cells:
        row = []
        for a in range(4):
            cell = [(1 - slip, *land(r, c, a))]
            cell += [(slip / 2, *land(r, c, side)) for side in sides[a]]
            row.append(cell)
        outcomes.append(row)
    description = f"{size}x{size} gridworld, goal 1 in the far corner, slip {slip}"
    return Task("gridworld", description, *outcome_tables(outcomes))


TASKS: dict[str, Callable[[], Task]] = {
    "bandit_low": bandit_low,
    "chain": chain,
    "gridworld": gridworld,
}

# The reconstructions of docs/ls_q.md, each as the experiments would run it (defaults).
VARIANTS: dict[str, QLearningConfig] = {
    "ls_q/per_state": LSQConfig(normalize="per_state"),
    "ls_q/discounted": LSQConfig(count="discounted"),
    "ls_q/per_state+discounted": LSQConfig(normalize="per_state", count="discounted"),
    "ls_q/aspiration": LSQConfig(normalize="aspiration"),
    "ls_q/aspiration_running": LSQConfig(normalize="aspiration", aspiration="running"),
    "ls_q/td_sign": LSQConfig(table="td_sign"),
    "ls_q/advantage_sign": LSQConfig(table="advantage_sign"),
    "ls_q/softmax": LSQConfig(selection="softmax"),
    "ls_q/aspiration+softmax": LSQConfig(normalize="aspiration", selection="softmax"),
    "ucb_q/per_state": UCBQConfig(normalize="per_state"),
    "ucb_q/aspiration": UCBQConfig(normalize="aspiration"),
}


def experiment_configs(config_path: Path = CONFIG) -> dict[str, QLearningConfig]:
    """Return {"experiment/condition": agent config} for every condition of every experiment
    in ``config_path`` that runs a tabular TD agent (lsq.td.config), composed with Hydra as
    its trials are: the experiment's trial overrides and the condition's (the task from
    the first problem where the trial does not name one; a sweep's per-problem numbers are
    not included).  Conditions whose overrides come from a tuning experiment's selection
    are known only after it has run; its candidates are conditions of their own."""
    from lsq.run.config import composer, to_trial
    from lsq.run.plan import Experiment
    from lsq.td.config import SCHEMAS

    config = yaml.safe_load(Path(config_path).read_text())
    out = {}
    with composer() as compose_one:
        for name, spec in config.get("experiments", {}).items():
            scale = next(iter(spec.get("scales") or {"paper": None}))
            experiment = Experiment(name, {"scales": {scale: {}}, **spec}, scale)
            tuned = getattr(experiment, "tuned", {})
            for condition, overrides in experiment.conditions.items():
                chosen = [*spec.get("trial", []), *overrides]
                agents = [o.split("=", 1)[1] for o in chosen if o.startswith("agent=")]
                if condition in tuned or not agents or agents[-1] not in SCHEMAS["agent"]:
                    continue
                if not any(o.startswith("task=") for o in chosen):
                    first = next(iter(experiment.problems.values()))
                    chosen = [o for o in first if o.startswith("task=")] + chosen
                out[f"{name}/{condition}"] = to_trial(compose_one(chosen)).agent
    return out


def all_configs(config_path: Path = CONFIG) -> dict[str, QLearningConfig]:
    """Return the experiments' configurations and ``VARIANTS``, equal configs merged under
    one name ("a = b" lists every name that runs it)."""
    named: dict[str, list[str]] = {}
    configs: dict[str, QLearningConfig] = {}
    for name, cfg in {**experiment_configs(config_path), **VARIANTS}.items():
        key = repr(asdict(cfg))
        named.setdefault(key, []).append(name)
        configs.setdefault(key, cfg)
    return {" = ".join(names): configs[key] for key, names in named.items()}


def run(task: Task, cfg: QLearningConfig, trials: int = TRIALS, budget: int | None = None) -> dict:
    """Return one row of the table: ``trials`` trials of ``cfg`` learning ``task`` for its
    budget, the fraction whose greedy policy is optimal and whether that passes."""
    return run_stacked(task, [cfg], trials, budget)[0]


def run_stacked(
    task: Task, cfgs: list[QLearningConfig], trials: int = TRIALS, budget: int | None = None
) -> list[dict]:
    """Return ``run(task, cfg)`` for every cfg of ``cfgs``, simulated together in one agent
    (they must differ only in lsq.td.agents.PER_TRIAL numbers).  Every configuration's
    trials use the same seeds and streams as alone, and every operation is elementwise
    over trials, so each row equals the one it gets alone (tests/test_sanity.py)."""
    budget = task.budget if budget is None else budget
    seeds = trial_seeds(SEED, 0, trials) * len(cfgs)
    n = len(seeds)
    per_trial = [cfg for cfg in cfgs for _ in range(trials)]
    agent = make_agent(
        per_trial, n, task.n_states + 1, task.n_actions, REWARD_BOUNDS,
        [stream(seq, AGENT) for seq in seeds],
    )  # fmt: skip
    world = UniformBlocks([stream(seq, TASK) for seq in seeds], 1, UNIFORM_BLOCK)
    ties = UniformBlocks([stream(seq, EVALUATION) for seq in seeds], 1, UNIFORM_BLOCK)
    cumulative = np.cumsum(task.prob, axis=2)
    gamma = agent.gamma
    gammas, which = np.unique(gamma, return_inverse=True)
    # Which actions are optimal (to ACTION_TOLERANCE), for the behaviour column, and the
    # value from the start that counts as optimal, per distinct discount.
    optimal_action = np.stack([optimal_actions(task, g) for g in gammas])[which]  # [n, s, a]
    good_enough = np.array([threshold(task, g) for g in gammas])[which]
    rows = np.arange(n)
    s = np.full(n, task.start)
    late, taken = budget - max(1, budget // 10), []
    for step in range(budget):
        a = agent.act(s)
        if step >= late:
            taken.append(optimal_action[rows, s, a])
        u = world.next()
        k = np.argmax(cumulative[s, a] > u, axis=1)
        s_next, r = task.next_state[s, a, k], task.reward[s, a, k]
        agent.update(s, a, r, s_next)
        s = np.where(s_next == task.terminal, task.start, s_next)
    policy = np.stack(
        [agent.greedy(np.full(n, state), ties.next()[:, 0]) for state in range(task.n_states)],
        axis=1,
    )
    success = task.policy_values(policy, gamma)[:, task.start] >= good_enough
    behaviour = np.mean(taken, axis=0)
    out = []
    for j in range(len(cfgs)):
        block = slice(j * trials, (j + 1) * trials)
        fraction = float(success[block].mean())
        out.append(
            {
                "task": task.name,
                "budget": budget,
                "trials": trials,
                "optimal_fraction": fraction,
                "passed": fraction >= PASS_FRACTION,
                # Not part of the rule: how often the agent itself took an optimal action
                # over the last 10% of the budget (exploration included).  A near-uniform
                # explorer can pass with its greedy policy while acting at random.
                "behaviour_optimal": float(behaviour[block].mean()),
            }
        )
    return out


def optimal_actions(task: Task, gamma: float) -> np.ndarray:
    """Return bool [states, actions]: Q* within ACTION_TOLERANCE of the state's best."""
    Q_star = task.optimal_q(gamma)
    return Q_star >= Q_star.max(axis=1, keepdims=True) - ACTION_TOLERANCE


def threshold(task: Task, gamma: float) -> float:
    """Return the value from the start that counts as optimal: V* - EPSILON (V* - V_unif)."""
    best = float(task.optimal_q(gamma).max(axis=1)[task.start])
    return best - EPSILON * (best - task.uniform_value(gamma))


def table(configs: dict[str, QLearningConfig] | None = None, trials: int = TRIALS) -> list[dict]:
    """Return the pass/fail table: one row per (configuration, task)."""
    configs = all_configs() if configs is None else configs
    tasks = [make() for make in TASKS.values()]
    # Configurations that differ only in numbers run stacked (run_stacked), one group each.
    groups: dict[tuple, list[str]] = {}
    for name, cfg in configs.items():
        groups.setdefault((type(cfg), shared_options(cfg)), []).append(name)
    results: dict[tuple[str, str], dict] = {}
    for names in groups.values():
        for task in tasks:
            stacked = run_stacked(task, [configs[n] for n in names], trials)
            results.update({(n, task.name): row for n, row in zip(names, stacked, strict=True)})
    return [{"config": name, **results[name, task.name]} for name in configs for task in tasks]


def report(rows: list[dict]) -> dict:
    """Return the JSON document: the protocol's constants, the tasks and the table."""
    tasks = {name: make() for name, make in TASKS.items()}
    return {
        "protocol": {
            "trials": TRIALS,
            "pass_fraction": PASS_FRACTION,
            "visits": VISITS,
            "epsilon": EPSILON,
            "seed": SEED,
        },
        "tasks": {
            name: {"description": t.description, "budget": t.budget} for name, t in tasks.items()
        },
        "table": rows,
        "passes_all": sorted(
            {r["config"] for r in rows}
            - {r["config"] for r in rows if not r["passed"]}
        ),
    }  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    """Command line: write the pass/fail table of every configuration as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", required=True, help="output file")
    parser.add_argument("--config", default=str(CONFIG), help="the pipeline's config.yaml")
    args = parser.parse_args(argv)
    rows = table(all_configs(Path(args.config)))
    Path(args.json).write_text(json.dumps(report(rows), indent=2) + "\n")
    width = max(len(r["config"]) for r in rows)
    for r in rows:
        verdict = "pass" if r["passed"] else "FAIL"
        print(
            f"{r['config']:<{width}}  {r['task']:<10} {r['optimal_fraction']:.2f}  {verdict}"
            f"  (acting optimally {r['behaviour_optimal']:.2f})"
        )


if __name__ == "__main__":
    main()
