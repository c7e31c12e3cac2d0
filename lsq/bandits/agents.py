"""Bandit agents (docs/methods.md section 2), each a selection rule plus an update.

State arrays are shaped [runs, arms] and named after the symbols: S (successes), F
(failures), n = S + F (pulls), Q (action values).  ``select(t, u)`` returns the arm of
every run for the pull after ``t`` pulls, using this step's uniforms ``u`` [runs,
uniforms_per_step] from each run's AGENT stream; ``update(arm, won)`` learns from it.

Shared rules: the first K pulls try the untried arms, uniformly at random among them
(so afterwards every arm has n >= 1 and no index is ever evaluated on an untried arm);
ties between maxima are broken uniformly at random.  Both rules spend the step's last
uniform, so every agent draws a fixed number of uniforms per step and a run's random
numbers never depend on what the other runs do.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import betainc, betaincinv

from lsq.bandits.config import (
    EpsilonGreedyConfig,
    LSConfig,
    QBanditConfig,
    ThompsonConfig,
    UCB1TunedConfig,
)
from lsq.ls import ls


def argmax_random_tie(values: np.ndarray, u: np.ndarray, tolerance: float = 0.0) -> np.ndarray:
    """Return per row the floor(u * m)-th (0-based) of the row's m maxima, in index order
    (maxima: values within ``tolerance`` of the row's largest)."""
    is_max = values >= values.max(axis=1, keepdims=True) - tolerance
    k = u * is_max.sum(axis=1)
    # The chosen arm is the number of arms j whose count of maxima in 0..j is <= k (the
    # last arm's count is m > k, so it never counts).  A loop over the few arms, each
    # step vectorised over runs, is much faster here than np.cumsum and argmax.
    seen = is_max[:, 0].astype(np.intp)
    arm = (seen <= k).astype(np.intp)
    for j in range(1, values.shape[1] - 1):
        seen += is_max[:, j]
        arm += seen <= k
    return arm


def try_untried(n: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Return per row an untried arm (n = 0), uniformly at random among them by u."""
    return argmax_random_tie(n == 0, u)


def zeros(runs: int, arms: int) -> np.ndarray:
    """Return a [runs, arms] float64 zero array, column-major: reductions over arms and
    column views are then fast, and ``cells`` indexes it flat."""
    return np.zeros((runs, arms), order="F")


def cells(arm: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Return the flat column-major index of (r, arm[r]) for every run r of ``rows``."""
    index = arm * len(rows)
    index += rows
    return index


class CountingAgent:
    """Keeps S (successes) and F (failures) per arm; n = S + F."""

    uniforms_per_step = 1

    def __init__(self, runs: int, arms: int):
        self.S = zeros(runs, arms)
        self.F = zeros(runs, arms)
        self.rows = np.arange(runs)

    @property
    def n(self) -> np.ndarray:
        """Return the pulls of each arm."""
        return self.S + self.F

    def update(self, arm: np.ndarray, won: np.ndarray) -> None:
        pulled = cells(arm, self.rows)
        self.S.ravel(order="F")[pulled] += won
        self.F.ravel(order="F")[pulled] += ~won


class LS(CountingAgent):
    """argmax_i LS(a = S_i, b = F_i, c, d), the reference (c, d) pooled over the other arms
    (``reference=pool``) or taken from the other arm with the highest mean (``best_other``;
    ties in that mean go to the lower index).

    ``aspiration=mean`` moves LS's neutral point 1/2 to the mean reward so far,
    m = sum_j S_j / sum_j n_j: the table is a_i = n_i p_i, b_i = n_i (1 - p_i) with
    p_i = clip(1/2 + S_i / n_i - m, 0, 1), so an arm above the agent's own average counts
    as winning more often than losing (LS-Q's normalize=aspiration on one state).
    """

    def __init__(self, cfg: LSConfig, runs: int, arms: int):
        super().__init__(runs, arms)
        self.reference = cfg.reference
        self.aspiration = cfg.aspiration

    def select(self, t: int, u: np.ndarray) -> np.ndarray:
        S, F = self.S, self.F
        K = S.shape[1]
        if t < K:
            return try_untried(self.n, u[:, 0])
        tolerance = 0.0
        if self.aspiration == "mean":
            # Real-valued tables: LS values equal in exact arithmetic (every p = 1/2 gives
            # LS = 1/2) may differ by rounding, so ties are taken within ASPIRATION_TIES.
            tolerance = ASPIRATION_TIES
            n = S + F
            m = S.sum(axis=1, keepdims=True) / n.sum(axis=1, keepdims=True)
            p = np.clip(0.5 + S / n - m, 0.0, 1.0)
            S, F = n * p, n * (1 - p)
        if self.reference == "pool" or K == 2:
            c = S.sum(axis=1, keepdims=True) - S
            d = F.sum(axis=1, keepdims=True) - F
        else:
            ref = best_other(S / (S + F))
            c = np.take_along_axis(S, ref, axis=1)
            d = np.take_along_axis(F, ref, axis=1)
        return argmax_random_tie(ls(S, F, c, d), u[:, 0], tolerance)


# LS lies in [0, 1]; rounding errors are ~1e-16 (lsq.td.agents.TIE_TOLERANCE, the same).
ASPIRATION_TIES = 1e-12


def best_other(mean: np.ndarray) -> np.ndarray:
    """Return ref[r, i]: the arm j != i with the highest mean (lowest index among ties)."""
    rows = np.arange(mean.shape[0])
    best = mean.argmax(axis=1)
    masked = mean.copy()
    masked[rows, best] = -np.inf
    second = masked.argmax(axis=1)
    is_best = np.arange(mean.shape[1]) == best[:, None]
    return np.where(is_best, second[:, None], best[:, None])


class UCB1Tuned(CountingAgent):
    """argmax_i mean_i + sqrt(ln t / n_i * min(1/4, V_i)),
    V_i = (sum of X^2)/n_i - mean_i^2 + sqrt(2 ln t / n_i); for 0/1 rewards sum X^2 = S_i."""

    def __init__(self, cfg: UCB1TunedConfig, runs: int, arms: int):
        super().__init__(runs, arms)

    def select(self, t: int, u: np.ndarray) -> np.ndarray:
        n = self.n
        if t < n.shape[1]:
            return try_untried(n, u[:, 0])
        log_t = math.log(t)
        mean = self.S / n
        V = mean - mean * mean + np.sqrt(2 * log_t / n)
        index = mean + np.sqrt(log_t / n * np.minimum(0.25, V))
        return argmax_random_tie(index, u[:, 0])


class EpsilonGreedy(CountingAgent):
    """With probability epsilon_t a uniformly random arm, else argmax of the mean S_i / n_i.

    epsilon_t is constant, or Auer et al.'s min(1, c K / (d^2 t)) at the t-th pull
    (t = 1, 2, ...), d given or each run's true gap.
    Uniforms per step: u[:, 0] decides exploration, u[:, 1] picks the arm.
    """

    uniforms_per_step = 2

    def __init__(self, cfg: EpsilonGreedyConfig, runs: int, arms: int, gap=None):
        super().__init__(runs, arms)
        self.cfg = cfg
        self.d = np.full(runs, cfg.d if cfg.d is not None else np.nan)
        if cfg.d is None and gap is not None:
            self.d = np.asarray(gap, dtype=np.float64)

    def epsilon(self, t: int) -> np.ndarray | float:
        """Return epsilon for the pull after t pulls, per run (decaying) or a float."""
        if self.cfg.schedule == "constant":
            return self.cfg.epsilon
        c, K, d = self.cfg.c, self.S.shape[1], self.d
        denominator = d * d * (t + 1)
        bound = np.divide(c * K, denominator, out=np.ones_like(d), where=denominator > 0)
        return np.minimum(1.0, bound)

    def select(self, t: int, u: np.ndarray) -> np.ndarray:
        K = self.S.shape[1]
        if t < K:
            return try_untried(self.n, u[:, 1])
        greedy = argmax_random_tie(self.S / self.n, u[:, 1])
        random_arm = (u[:, 1] * K).astype(np.intp)
        return np.where(u[:, 0] < self.epsilon(t), random_arm, greedy)


class QBandit:
    """One-state Q-learning: Q_i += alpha (r - Q_i) from Q = 0; epsilon-greedy on Q (u[:, 0]
    decides exploration, u[:, 1] picks the arm) or softmax P(i) ~ exp(Q_i / tau) (u[:, 1]
    inverts the cumulative distribution)."""

    uniforms_per_step = 2

    def __init__(self, cfg: QBanditConfig, runs: int, arms: int):
        self.cfg = cfg
        self.Q = zeros(runs, arms)
        self.n = zeros(runs, arms)
        self.rows = np.arange(runs)

    def select(self, t: int, u: np.ndarray) -> np.ndarray:
        Q, K = self.Q, self.Q.shape[1]
        if t < K:
            return try_untried(self.n, u[:, 1])
        if self.cfg.selection == "softmax":
            preference = np.exp((Q - Q.max(axis=1, keepdims=True)) / self.cfg.tau)
            cdf = np.cumsum(preference, axis=1)
            return (cdf <= u[:, 1:2] * cdf[:, -1:]).sum(axis=1)
        greedy = argmax_random_tie(Q, u[:, 1])
        random_arm = (u[:, 1] * K).astype(np.intp)
        return np.where(u[:, 0] < self.cfg.epsilon, random_arm, greedy)

    def update(self, arm: np.ndarray, won: np.ndarray) -> None:
        pulled, alpha = cells(arm, self.rows), self.cfg.alpha
        Q = self.Q.ravel(order="F")
        Q[pulled] += alpha * (won - Q[pulled])
        self.n.ravel(order="F")[pulled] += 1


class Thompson(CountingAgent):
    """argmax_i theta_i, theta_i ~ Beta(prior_alpha + S_i, prior_beta + F_i), drawn by
    inverting the Beta CDF at u[:, i]; u[:, K] breaks ties and picks untried arms.

    Inverting the CDF (scipy's ``betaincinv``) costs about five evaluations of the CDF
    itself, so ``select`` inverts only where the argmax needs it: it draws theta_c of a
    candidate arm c (the best posterior mean), and an arm j can beat it only if theta_j
    >= theta_c, that is u_j >= F_j(theta_c).  Arms with u_j below F_j(theta_c) by more
    than ``SCREEN`` (far beyond the inversion's error) lose for certain and are not
    inverted; every other theta is computed exactly as before, so the choices are those
    of inverting every arm (tests/test_bandit_agents.py checks it step by step).
    """

    SCREEN = 1e-9

    def __init__(self, cfg: ThompsonConfig, runs: int, arms: int):
        super().__init__(runs, arms)
        self.cfg = cfg
        self.uniforms_per_step = arms + 1

    def posterior(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the Beta posterior's parameters (a, b), each [runs, arms]."""
        return self.cfg.prior_alpha + self.S, self.cfg.prior_beta + self.F

    def select(self, t: int, u: np.ndarray) -> np.ndarray:
        K = self.S.shape[1]
        if t < K:
            return try_untried(self.n, u[:, K])
        a, b = self.posterior()
        rows = np.arange(len(a))
        c = np.argmax(a / (a + b), axis=1)
        theta_c = betaincinv(a[rows, c], b[rows, c], u[rows, c])
        other = np.ones(a.shape, dtype=bool)
        other[rows, c] = False
        u_other = u[:, :K][other]
        # The other arms, run by run: F_j(theta_c), then theta_j only where u_j reaches it.
        level = betainc(a[other], b[other], np.repeat(theta_c, K - 1))
        maybe = u_other >= level - self.SCREEN
        theta_other = np.full(u_other.shape, -np.inf)
        theta_other[maybe] = betaincinv(a[other][maybe], b[other][maybe], u_other[maybe])
        theta = np.empty(a.shape)
        theta[rows, c] = theta_c
        theta[other] = theta_other
        return argmax_random_tie(theta, u[:, K])


def make_agent(cfg, runs: int, arms: int, *, gap: np.ndarray | None = None):
    """Return the vectorised agent named by ``cfg.name`` for ``runs`` runs of ``arms`` arms.

    ``gap`` (per run, best minus second-best probability) is needed only by the decaying
    epsilon-greedy agent with ``d=None``.
    """
    if cfg.name == "ls":
        return LS(cfg, runs, arms)
    if cfg.name == "ucb1_tuned":
        return UCB1Tuned(cfg, runs, arms)
    if cfg.name == "epsilon_greedy":
        if cfg.schedule == "decaying" and cfg.d is None and gap is None:
            raise ValueError("epsilon_greedy with d=None needs each run's gap")
        return EpsilonGreedy(cfg, runs, arms, gap)
    if cfg.name == "q_bandit":
        return QBandit(cfg, runs, arms)
    if cfg.name == "thompson":
        return Thompson(cfg, runs, arms)
    raise ValueError(
        f"unknown bandit agent {cfg.name!r}; known: ls, ucb1_tuned, epsilon_greedy, "
        "q_bandit, thompson"
    )
