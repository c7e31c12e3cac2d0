"""Structured configs of the bandit task and the bandit agents (Hydra groups task, agent).

Each dataclass's first field ``name`` is its Hydra option name; ``__post_init__`` checks
ranges, so a bad override fails with the key named (``agent.epsilon=1.5 is out of range``)
before any simulation starts.  The defaults here and in ``config/hydra`` agree.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lsq.validation import ConfigError, check_choice, check_range


@dataclass
class BanditTaskConfig:
    """A K-armed Bernoulli bandit: fixed arm probabilities, or drawn per run (uniform prior)."""

    name: str = "bandit"
    probs: list[float] | None = field(default_factory=lambda: [0.6, 0.4])
    prior: str = "fixed"  # fixed: use probs; uniform: each run draws K probs i.i.d. U(0, 1)
    arms: int = 2  # K when prior=uniform (with prior=fixed, K = len(probs))
    horizon: int = 10000
    checkpoints: int = 100

    def __post_init__(self) -> None:
        check_choice("task.prior", self.prior, ["fixed", "uniform"])
        if self.prior == "fixed":
            if self.probs is None:
                raise ConfigError("task.probs=None: prior=fixed needs the arm probabilities")
            for i, p in enumerate(self.probs):
                check_range(f"task.probs[{i}]", p, 0.0, 1.0)
            if len(self.probs) < 2:
                raise ConfigError(f"task.probs={list(self.probs)!r}: a bandit needs >= 2 arms")
        else:
            check_range("task.arms", self.arms, 2)
        check_range("task.horizon", self.horizon, 1)
        check_range("task.checkpoints", self.checkpoints, 1, self.horizon)

    @property
    def n_arms(self) -> int:
        """Return K, the number of arms."""
        return len(self.probs) if self.prior == "fixed" else self.arms


@dataclass
class LSConfig:
    """The LS agent: argmax_i LS(S_i, F_i, c_i, d_i) (docs/methods.md section 2)."""

    name: str = "ls"
    reference: str = "pool"  # pool: c, d summed over the other arms; best_other: best mean
    # none: the published LS on the counts (S_i, F_i); mean: LS's neutral point 1/2 moved to
    # the agent's mean reward so far, a_i = n_i p_i with p_i = clip(1/2 + S_i/n_i - m, 0, 1),
    # m = sum S / sum n (our reconstruction, docs/ls_q.md; LS-Q's normalize=aspiration)
    aspiration: str = "none"

    def __post_init__(self) -> None:
        check_choice("agent.reference", self.reference, ["pool", "best_other"])
        check_choice("agent.aspiration", self.aspiration, ["none", "mean"])


@dataclass
class UCB1TunedConfig:
    """UCB1-Tuned (Auer, Cesa-Bianchi and Fischer 2002); it has no parameters."""

    name: str = "ucb1_tuned"


@dataclass
class EpsilonGreedyConfig:
    """Greedy on sample means, a uniformly random arm with probability epsilon_t.

    ``schedule=decaying`` is Auer et al.'s (2002) epsilon_t = min(1, c K / (d^2 t)); d is a
    lower bound on the gap between the best and second-best arm, and ``d=None`` uses each
    run's true gap, as Auer et al. did in their experiments (an oracle choice).
    """

    name: str = "epsilon_greedy"
    epsilon: float = 0.1  # used with schedule=constant
    schedule: str = "constant"
    c: float = 0.15
    d: float | None = None

    def __post_init__(self) -> None:
        check_range("agent.epsilon", self.epsilon, 0.0, 1.0)
        check_choice("agent.schedule", self.schedule, ["constant", "decaying"])
        check_range("agent.c", self.c, 0.0, low_open=True)
        if self.d is not None:
            check_range("agent.d", self.d, 0.0, 1.0, low_open=True)


@dataclass
class QBanditConfig:
    """One-state Q-learning: Q_i += alpha (r - Q_i), Q initialised 0."""

    name: str = "q_bandit"
    alpha: float = 0.1
    selection: str = "epsilon_greedy"  # or softmax (Boltzmann, temperature tau)
    epsilon: float = 0.1
    tau: float = 0.1

    def __post_init__(self) -> None:
        check_range("agent.alpha", self.alpha, 0.0, 1.0, low_open=True)
        check_choice("agent.selection", self.selection, ["epsilon_greedy", "softmax"])
        check_range("agent.epsilon", self.epsilon, 0.0, 1.0)
        check_range("agent.tau", self.tau, 0.0, low_open=True)


@dataclass
class ThompsonConfig:
    """Thompson sampling with a Beta(prior_alpha, prior_beta) prior on each arm."""

    name: str = "thompson"
    prior_alpha: float = 1.0
    prior_beta: float = 1.0

    def __post_init__(self) -> None:
        check_range("agent.prior_alpha", self.prior_alpha, 0.0, low_open=True)
        check_range("agent.prior_beta", self.prior_beta, 0.0, low_open=True)


AgentConfig = LSConfig | UCB1TunedConfig | EpsilonGreedyConfig | QBanditConfig | ThompsonConfig

SCHEMAS = {
    "task": {"bandit": BanditTaskConfig},
    "agent": {
        "ls": LSConfig,
        "ucb1_tuned": UCB1TunedConfig,
        "epsilon_greedy": EpsilonGreedyConfig,
        "q_bandit": QBanditConfig,
        "thompson": ThompsonConfig,
    },
}
