"""Structured configs of the tabular TD agents (Hydra group ``agent``, docs/methods.md section 3).

Each dataclass is registered by ``lsq/run/config.py`` as ``agent/base_<name>``; the YAML files
in ``config/hydra/agent/`` put their values on top.  ``__post_init__`` validates, so a
bad override fails when the config is turned into objects, before any simulation.
"""

from __future__ import annotations

from dataclasses import dataclass

from lsq.validation import ConfigError, check_choice, check_range

# alpha = 1/N[s,a] (sample average).  With gamma = 0 on one state this turns Q into the
# empirical mean reward, which is how LS-Q reduces to the LS bandit (docs/methods.md section 3).
ALPHA_SCHEDULES = ("constant", "harmonic")


@dataclass
class QLearningConfig:
    """What every Q-learning agent shares: the learning rate and the discount."""

    name: str = "q_learning"
    alpha: float = 0.1
    # 0.95 per 0.05-s control step: a horizon 1 / (1 - gamma) of 20 steps = 1 s, the 0.9 of
    # the 0.1-s period before (docs/giant_swing.md, third pass of the calibration search)
    gamma: float = 0.95
    alpha_schedule: str = "constant"

    def __post_init__(self) -> None:
        check_range("agent.alpha", self.alpha, 0.0, 1.0, low_open=True)
        check_range("agent.gamma", self.gamma, 0.0, 1.0, high_open=True)
        check_choice("agent.alpha_schedule", self.alpha_schedule, ALPHA_SCHEDULES)


@dataclass
class QEpsilonGreedyConfig(QLearningConfig):
    """Q-learning choosing a uniformly random action with probability epsilon."""

    name: str = "q_egreedy"
    epsilon: float = 0.1

    def __post_init__(self) -> None:
        super().__post_init__()
        check_range("agent.epsilon", self.epsilon, 0.0, 1.0)


@dataclass
class QDecayingEpsilonConfig(QEpsilonGreedyConfig):
    """Epsilon-greedy whose epsilon in a state is epsilon * k / (k + visits of the state)."""

    name: str = "q_egreedy_decay"
    decay_visits: float = 100.0  # k: the visits of a state after which its epsilon halves

    def __post_init__(self) -> None:
        super().__post_init__()
        check_range("agent.decay_visits", self.decay_visits, 0.0, None, low_open=True)


@dataclass
class QSoftmaxConfig(QLearningConfig):
    """Q-learning choosing action a with probability exp(Q[s,a]/tau) / sum_b exp(Q[s,b]/tau)."""

    name: str = "q_softmax"
    # Rewards lie in [0, 1] and Q in [0, 1/(1-gamma)] = [0, 20]; the Q gaps between
    # postures in one state are of the order of one step's reward differences (0.01-0.3).
    # tau = 0.1 makes a gap of 0.1 (a tenth of the reward range) an e-fold preference and
    # a gap of 0.3 a 20-fold one: greedy-ish once values separate, exploring before.
    tau: float = 0.1

    def __post_init__(self) -> None:
        super().__post_init__()
        check_range("agent.tau", self.tau, 0.0, None, low_open=True)


# How Q values become LS's win rates p in [0, 1] (docs/ls_q.md): the task-implied bounds,
# the state's own min/max, or the global width centred on the agent's aspiration level.
NORMALIZATIONS = ("global", "per_state", "aspiration")
# The aspiration level of a state with normalize=aspiration: the visit-weighted mean of its
# action values, or a running average of its TD targets.
ASPIRATIONS = ("visit_mean", "running")
# Where LS-Q's contingency table comes from: count-weighted normalised values, or wins and
# losses counted from the sign of each visit's TD error or of its advantage.
TABLES = ("values", "td_sign", "advantage_sign")
SELECTIONS = ("argmax", "softmax")


@dataclass
class NormalizedConfig(QLearningConfig):
    """What LS-Q and UCB-Q share: how Q values are mapped to p in [0, 1]."""

    normalize: str = "global"
    aspiration: str = "visit_mean"

    def __post_init__(self) -> None:
        super().__post_init__()
        check_choice("agent.normalize", self.normalize, NORMALIZATIONS)
        check_choice("agent.aspiration", self.aspiration, ASPIRATIONS)


@dataclass
class LSQConfig(NormalizedConfig):
    """LS-Q: argmax (or softmax) of LS over a contingency table per state (our reconstruction)."""

    name: str = "ls_q"
    count: str = "visits"
    reference: str = "pool"
    table: str = "values"
    selection: str = "argmax"
    # selection=softmax: P(a) ~ exp(LS_a / tau).  LS lies in [0, 1], the range of one step's
    # reward, so this is q_softmax's temperature on the same scale: an e-fold preference
    # per tenth of the range.
    tau: float = 0.1

    def __post_init__(self) -> None:
        super().__post_init__()
        check_choice("agent.count", self.count, ("visits", "discounted"))
        check_choice("agent.reference", self.reference, ("pool",))
        check_choice("agent.table", self.table, TABLES)
        check_choice("agent.selection", self.selection, SELECTIONS)
        check_range("agent.tau", self.tau, 0.0, None, low_open=True)
        if self.table != "values" and self.normalize != "global":
            raise ConfigError(
                f"agent.normalize={self.normalize!r} has no effect with agent.table="
                f"{self.table!r} (its wins are counted, not normalised): leave it 'global'"
            )
        if self.count == "discounted" and self.alpha_schedule == "harmonic":
            raise ConfigError(
                "agent.count='discounted' needs a constant alpha "
                "(N <- (1-alpha) N + 1), not agent.alpha_schedule='harmonic'"
            )


@dataclass
class UCBQConfig(NormalizedConfig):
    """UCB-Q: UCB1-Tuned's index on normalised Q values with visit counts."""

    name: str = "ucb_q"


SCHEMAS = {
    "agent": {
        "q_egreedy": QEpsilonGreedyConfig,
        "q_egreedy_decay": QDecayingEpsilonConfig,
        "q_softmax": QSoftmaxConfig,
        "ls_q": LSQConfig,
        "ucb_q": UCBQConfig,
    }
}
