"""Tabular Q-learning agents, vectorised over the trials of a chunk (docs/methods.md section 3).

Every agent keeps, for each trial, a table ``Q[trial, state, action]`` (initially 0) and
visit counts ``N[trial, state, action]``, and learns by Q-learning,

    Q[s,a] += alpha * (r + gamma * max_a' Q[s',a'] - Q[s,a]),    N[s,a] += 1.

They differ only in ``select``, how they choose an action in the current state, and in
``greedy``, the same rule with its random exploration switched off (for evaluation
episodes: argmax Q for epsilon-greedy and softmax; LS-Q and UCB-Q's rules are already
deterministic up to ties, so theirs is ``select`` itself):

- ``QEpsilonGreedy``: a uniformly random action with probability epsilon, else greedy.
- ``QSoftmax``: Boltzmann, P(a) proportional to exp(Q[s,a] / tau).
- ``LSQ``: argmax of LS(a, b, c, d) over count-weighted normalised values p = (Q - Q_lo) /
  (Q_hi - Q_lo), with a = N_i p_i, b = N_i (1-p_i) and the other actions pooled as the
  reference (our reconstruction of the paper's LS-Q).  Options (docs/ls_q.md): how p is
  made (``normalize``: global, per_state, aspiration), the counts (``count``), a table
  of wins and losses counted from TD-error signs instead of values (``table``), and
  softmax instead of argmax selection (``selection``).
- ``UCBQ``: UCB1-Tuned's index on the same p (same ``normalize`` options), with the
  running variance of normalised TD targets.

Stacking: an agent may be given one config per trial instead of one for all.  The
trials of one agent class may then differ in the numeric parameters ``PER_TRIAL``
(alpha, gamma, epsilon, tau; held as arrays [trials]) and must agree on everything else
(``shared_options``), so one agent runs several problems of a sensitivity grid; each
trial's numbers are the ones it gets alone, because every operation is elementwise over
trials.  LS-Q's trials may differ in their reading too (``READING_OPTIONS``): those get
one ``LSQReadings``, each option a per-trial mask, so the nine readings of a robustness
study pay one agent's NumPy calls per step.  Trials that differ in class or in other
options (epsilon-greedy beside UCB-Q, two UCB-Q normalisations) get a ``StackedAgents``
from ``make_agent``: one such agent per group (``option_groups``), each call's rows
routed to their own.

Subsets of trials: ``act``, ``update`` and ``greedy`` take ``rows``, the trials that
take this step (their arrays then of those trials, in order; None: every trial), so
trials whose episodes end at different steps each go on at their own pace, with the
per-trial parameters (alpha, gamma, epsilon, tau, Q_lo, Q_hi) of those rows.
``update(..., terminal=)`` does not bootstrap from a terminal state.  Q's bounds come
from the domain's bounds of one step's reward (``q_bounds``): a return may have any
length >= 1, so Q_lo = min(r_min, r_min / (1 - gamma)), Q_hi = max(r_max, r_max / (1 -
gamma)); LS-Q's global and aspiration normalisations and UCB-Q read them.

Random numbers: each trial owns a Generator and every step it takes consumes a fixed
number of its uniforms (``uniforms_per_step``), drawn in blocks of steps, so a trial's
choices do not depend on the chunk it runs in.  Ties between maxima (within
``TIE_TOLERANCE``, so two values that differ only by rounding are tied) are broken
uniformly at random with one of those uniforms: the k-th tied action, k = floor(u *
number tied).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict

import numpy as np

from lsq.ls import ls
from lsq.td.config import QLearningConfig

# Values closer than this are tied.  Q lies in [Q_lo, Q_hi] (q_bounds) and LS in [0, 1]; genuine
# differences there are many orders of magnitude larger than rounding errors (~1e-15).
TIE_TOLERANCE = 1e-12
# Steps of uniforms drawn per trial at a time; any value gives the same numbers.
UNIFORM_BLOCK = 1024
# The numeric parameters that may differ between the trials of one agent.
PER_TRIAL = ("alpha", "gamma", "epsilon", "tau")
# LS-Q's reading options (docs/ls_q.md): the trials of one ``LSQReadings`` may differ in
# these as well.
READING_OPTIONS = ("normalize", "aspiration", "count", "table", "selection")


def shared_options(cfg: QLearningConfig, per_trial: tuple[str, ...] = PER_TRIAL) -> tuple:
    """Return what the trials of one agent must share: the config less ``per_trial``."""
    return tuple((k, v) for k, v in asdict(cfg).items() if k not in per_trial)


def per_trial_configs(
    cfg: QLearningConfig | Sequence[QLearningConfig],
    n_trials: int,
    per_trial: tuple[str, ...] = PER_TRIAL,
) -> list[QLearningConfig]:
    """Return one config per trial: ``cfg`` repeated, or ``cfg`` itself if a sequence.

    Raises ValueError if the sequence is not ``n_trials`` long or its configs differ in
    more than ``per_trial`` (the agent class's ``per_trial``).
    """
    if isinstance(cfg, QLearningConfig):
        return [cfg] * n_trials
    cfgs = list(cfg)
    if len(cfgs) != n_trials:
        raise ValueError(f"need one agent config per trial: {len(cfgs)} for {n_trials} trials")
    options = {shared_options(c, per_trial) for c in cfgs}
    if len(options) > 1:
        raise ValueError(
            f"the trials of one agent may differ only in {', '.join(per_trial)}; "
            f"got {sorted(map(dict, options), key=repr)}"
        )
    return cfgs


class UniformBlocks:
    """Per-trial uniforms, ``per_step`` of them per step, drawn from each trial's stream.

    Each trial advances on its own: ``next(rows)`` takes a step of the trials ``rows``
    only, and a trial's block is refilled from its own Generator when it is used up, so a
    trial's uniforms are the same sequence whichever steps the other trials take.
    """

    def __init__(self, rngs: Sequence[np.random.Generator], per_step: int, block: int):
        self.rngs, self.per_step, self.block = list(rngs), per_step, block
        self.buffer = np.empty((len(self.rngs), block, per_step))
        self.position = np.full(len(self.rngs), block, dtype=np.int64)  # per trial
        self.aligned = True  # every trial at the same position

    def _refill(self, rows) -> None:
        # Row-major (step, k) blocks give the same sequence as scalar draws.
        for i in rows:
            self.buffer[i] = self.rngs[i].random((self.block, self.per_step))
        self.position[rows] = 0

    def next(self, rows: np.ndarray | None = None) -> np.ndarray:
        """Return the next step's uniforms of every trial, shape [trials, per_step], or of
        the trials ``rows`` (int indices) only, shape [len(rows), per_step]."""
        if rows is None and self.aligned:
            position = int(self.position[0])
            if position == self.block:
                self.buffer = np.stack(
                    [rng.random((self.block, self.per_step)) for rng in self.rngs]
                )
                self.position[...] = position = 0
            self.position += 1
            return self.buffer[:, position]
        rows = np.arange(len(self.rngs)) if rows is None else np.asarray(rows)
        self._refill(rows[self.position[rows] == self.block])
        u = self.buffer[rows, self.position[rows]]
        self.position[rows] += 1
        self.aligned = bool((self.position == self.position[0]).all())
        return u


def choose_among(allowed: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Return, per row, the floor(u * count)-th True column of ``allowed`` [rows, actions]."""
    count = allowed.sum(axis=1)
    k = np.minimum((u * count).astype(np.int64), count - 1)
    return np.argmax(np.cumsum(allowed, axis=1) > k[:, None], axis=1)


def argmax_random_tie(values: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Return, per row, a uniformly chosen column among the maxima of ``values``."""
    best = values.max(axis=1, keepdims=True)
    return choose_among(values >= best - TIE_TOLERANCE, u)


def untried_first(N_s: np.ndarray, index: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Return an untried action (N = 0) where a row has one, else the argmax of ``index``."""
    untried = N_s == 0
    has_untried = untried.any(axis=1)
    if not has_untried.any():  # the same choices as below, without the unused half
        return argmax_random_tie(index, u)
    if has_untried.all():
        return choose_among(untried, u)
    # Rows with an untried action may hold undefined (nan) indices: mask them out.
    index = np.where(has_untried[:, None], 0.0, index)
    return np.where(has_untried, choose_among(untried, u), argmax_random_tie(index, u))


def subset(values: np.ndarray, rows: np.ndarray | None) -> np.ndarray:
    """Return the per-trial ``values`` of the trials ``rows`` (None: every trial's, as is)."""
    return values if rows is None else values[rows]


def q_bounds(reward_bounds: tuple[float, float], gamma: np.ndarray) -> tuple:
    """Return (Q_lo, Q_hi) [trials]: the bounds of a discounted return of any length >= 1
    (an episode may end at any step) with each reward in ``reward_bounds``."""
    r_min, r_max = reward_bounds
    return np.minimum(r_min, r_min / (1 - gamma)), np.maximum(r_max, r_max / (1 - gamma))


class QLearningAgent:
    """Q-learning's tables and update; subclasses supply ``select``.

    ``act``, ``update`` and ``greedy`` (and the helpers below them) take ``rows``: the
    trials (int indices) they act on, their arrays then of those trials in order; None
    (every trial) is the fast path of a chunk whose trials are all in the same phase.
    """

    uniforms_per_step = 1
    per_trial = PER_TRIAL  # what the trials of one agent may differ in

    def __init__(
        self,
        cfg: QLearningConfig | Sequence[QLearningConfig],
        n_trials: int,
        n_states: int,
        n_actions: int,
        reward_bounds: tuple[float, float],
        rngs: Sequence[np.random.Generator],
    ):
        if len(rngs) != n_trials:
            raise ValueError(f"need one Generator per trial: {len(rngs)} for {n_trials} trials")
        r_min, r_max = reward_bounds
        if not r_max > r_min:
            raise ValueError(f"reward_bounds must satisfy r_min < r_max, got {reward_bounds}")
        self.cfgs = per_trial_configs(cfg, n_trials, self.per_trial)
        self.cfg = self.cfgs[0]  # the shared options
        self.alpha, self.gamma = self.parameter("alpha"), self.parameter("gamma")
        self.harmonic = self.cfg.alpha_schedule == "harmonic"
        self.Q = np.zeros((n_trials, n_states, n_actions))
        self.N = np.zeros((n_trials, n_states, n_actions))
        # Bounds of Q implied by the rewards (q_bounds): for rewards in [0, 1], [0, 1/(1-gamma)].
        self.Q_lo, self.Q_hi = q_bounds(reward_bounds, self.gamma)
        self.trials = np.arange(n_trials)
        self.uniforms = UniformBlocks(rngs, self.uniforms_per_step, UNIFORM_BLOCK)
        self.normalize = getattr(self.cfg, "normalize", "global")
        # normalize=aspiration with aspiration=running: V[trial, state], the running
        # average of the state's TD targets (step alpha, or 1/N[s] with harmonic alpha).
        self.running = self.normalize == "aspiration" and self.cfg.aspiration == "running"
        self.V = np.zeros((n_trials, n_states)) if self.running else None

    def parameter(self, name: str) -> np.ndarray:
        """Return the numeric parameter ``name`` of every trial, shape [trials]."""
        return np.array([getattr(c, name) for c in self.cfgs], dtype=np.float64)

    @property
    def n_actions(self) -> int:
        """Return the number of actions."""
        return self.Q.shape[2]

    def act(self, s: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Return each trial's action in its state ``s`` (consumes its uniforms)."""
        return self.select(s, self.uniforms.next(rows), rows)

    def select(self, s: np.ndarray, u: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Return actions in states ``s`` given this step's uniforms ``u``."""
        raise NotImplementedError

    def greedy(self, s: np.ndarray, u: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Return the actions of the policy without exploration: argmax Q[s], ties broken
        by ``u`` [trials] (LS-Q and UCB-Q: their own deterministic rule)."""
        return argmax_random_tie(self.Q[subset(self.trials, rows), s], u)

    def count(self, s: np.ndarray, a: np.ndarray, rows: np.ndarray | None = None) -> None:
        """Count the visit of (s, a): N[s,a] += 1."""
        self.N[subset(self.trials, rows), s, a] += 1

    def update(
        self,
        s: np.ndarray,
        a: np.ndarray,
        r: np.ndarray,
        s_next: np.ndarray,
        rows: np.ndarray | None = None,
        terminal: np.ndarray | None = None,
    ) -> np.ndarray:
        """Learn from one transition of each trial; return |delta Q[s,a]|.

        ``terminal`` (bool, or None: none is): the transition ended in a terminal state,
        whose value is 0, so the target is r alone; elsewhere (a time-out included) it
        bootstraps, r + gamma max_a' Q[s', a'].
        """
        t, Q, N = subset(self.trials, rows), self.Q, self.N
        self.count(s, a, rows)
        alpha = 1.0 / N[t, s, a] if self.harmonic else subset(self.alpha, rows)
        future = Q[t, s_next].max(axis=1)
        if terminal is not None:
            future = np.where(terminal, 0.0, future)
        target = r + subset(self.gamma, rows) * future
        self.observe_target(s, a, target, rows)  # before Q[s, a] moves: TD errors need the old Q
        delta = alpha * (target - Q[t, s, a])
        Q[t, s, a] += delta
        if self.running:
            N_state = N[t, s].sum(axis=1)
            step = 1.0 / N_state if self.harmonic else subset(self.alpha, rows)
            self.V[t, s] += step * (target - self.V[t, s])
        return np.abs(delta)

    def observe_target(self, s, a, target, rows: np.ndarray | None = None) -> None:
        """Hook for agents that keep statistics of TD targets (UCB-Q, LS-Q's counted
        tables), called after N[s,a] is counted and before Q[s,a] is updated."""

    def aspiration_level(
        self, s: np.ndarray, Q_s: np.ndarray, N_s: np.ndarray, rows: np.ndarray | None = None
    ) -> np.ndarray:
        """Return each trial's aspiration level in state s, shape [trials, 1].

        visit_mean: sum_a N[s,a] Q[s,a] / sum_a N[s,a] (0 where the state is unvisited),
        the value the agent's own choices there have earned it on average; running:
        V[s], the running average of the state's TD targets.
        """
        if self.running:
            return self.V[subset(self.trials, rows), s][:, None]
        visits = N_s.sum(axis=1, keepdims=True)
        weighted = (N_s * Q_s).sum(axis=1, keepdims=True)
        return np.divide(weighted, visits, out=np.zeros_like(visits), where=visits > 0)

    def normalized(
        self, Q_s: np.ndarray, level: np.ndarray | None = None, rows: np.ndarray | None = None
    ) -> np.ndarray:
        """Return p [trials, actions] of the Q rows ``Q_s`` by the ``normalize`` option.

        global: p = clip((Q - Q_lo) / (Q_hi - Q_lo), 0, 1) with the reward-implied bounds;
        per_state: p = (Q - min_a Q) / (max_a Q - min_a Q), 1/2 where all are equal;
        aspiration: p = clip(1/2 + (Q - level) / (Q_hi - Q_lo), 0, 1), the global width
        with LS's neutral point 1/2 at the aspiration ``level`` [trials, 1].
        """
        Q_lo, Q_hi = subset(self.Q_lo, rows)[:, None], subset(self.Q_hi, rows)[:, None]
        if self.normalize == "global":
            return np.clip((Q_s - Q_lo) / (Q_hi - Q_lo), 0.0, 1.0)
        if self.normalize == "aspiration":
            if level is None:
                raise ValueError("normalize='aspiration' needs the aspiration level")
            return np.clip(0.5 + (Q_s - level) / (Q_hi - Q_lo), 0.0, 1.0)
        lo = Q_s.min(axis=1, keepdims=True)
        span = Q_s.max(axis=1, keepdims=True) - lo
        # A state whose actions all have one value gives every action p = 1/2.
        safe = np.where(span > 0, span, 1.0)
        return np.where(span > 0, (Q_s - lo) / safe, 0.5)

    def p_of(
        self, s: np.ndarray, Q_s: np.ndarray, N_s: np.ndarray, rows: np.ndarray | None = None
    ) -> np.ndarray:
        """Return p [trials, actions] in states ``s``, with the aspiration level if used."""
        aspiration = self.normalize == "aspiration"
        level = self.aspiration_level(s, Q_s, N_s, rows) if aspiration else None
        return self.normalized(Q_s, level, rows)


class QEpsilonGreedy(QLearningAgent):
    """Q-learning; with probability epsilon a uniformly random action, else greedy."""

    uniforms_per_step = 2  # u[:, 0]: explore or not; u[:, 1]: which action (or which tie)

    def __init__(self, cfg, n_trials, n_states, n_actions, reward_bounds, rngs):
        super().__init__(cfg, n_trials, n_states, n_actions, reward_bounds, rngs)
        self.epsilon = self.parameter("epsilon")

    def select(self, s, u, rows=None):
        Q_s = self.Q[subset(self.trials, rows), s]
        explore = u[:, 0] < self.exploration(s, rows)
        random_action = np.minimum((u[:, 1] * self.n_actions).astype(np.int64), self.n_actions - 1)
        return np.where(explore, random_action, argmax_random_tie(Q_s, u[:, 1]))

    def exploration(self, s: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Return each trial's probability of a random action in its state ``s``: epsilon."""
        return subset(self.epsilon, rows)


class QDecayingEpsilon(QEpsilonGreedy):
    """Epsilon-greedy whose epsilon in a state shrinks with the state's visits n_s:
    epsilon * k / (k + n_s), k = ``decay_visits`` (epsilon halves after k visits).

    The worked example of docs/design.md, "How to add an agent".
    """

    def __init__(self, cfg, n_trials, n_states, n_actions, reward_bounds, rngs):
        super().__init__(cfg, n_trials, n_states, n_actions, reward_bounds, rngs)
        self.decay_visits = self.parameter("decay_visits")

    def exploration(self, s, rows=None):
        k = subset(self.decay_visits, rows)
        visits = self.N[subset(self.trials, rows), s].sum(axis=1)
        return subset(self.epsilon, rows) * k / (k + visits)


class QSoftmax(QLearningAgent):
    """Q-learning; action a with probability exp(Q[s,a]/tau) / sum_b exp(Q[s,b]/tau)."""

    def __init__(self, cfg, n_trials, n_states, n_actions, reward_bounds, rngs):
        super().__init__(cfg, n_trials, n_states, n_actions, reward_bounds, rngs)
        self.tau = self.parameter("tau")[:, None]

    def select(self, s, u, rows=None):
        Q_s = self.Q[subset(self.trials, rows), s]
        cumulative = np.cumsum(self.probabilities(Q_s, rows), axis=1)
        # Inverse CDF: the first action whose cumulative probability exceeds u.
        a = np.argmax(cumulative > u[:, :1] * cumulative[:, -1:], axis=1)
        return np.minimum(a, self.n_actions - 1)

    def probabilities(self, Q_s: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Return the Boltzmann probabilities [trials, actions] of the Q rows ``Q_s``."""
        # Subtracting the row maximum leaves the probabilities unchanged and keeps exp <= 1.
        weights = np.exp((Q_s - Q_s.max(axis=1, keepdims=True)) / subset(self.tau, rows))
        return weights / weights.sum(axis=1, keepdims=True)


def win_weight(x: np.ndarray) -> np.ndarray:
    """Return 1 where x > 0, 0 where x < 0 and 1/2 where |x| <= TIE_TOLERANCE (no evidence
    either way): how much of a visit counts as a win in LS-Q's counted tables."""
    return np.where(x > TIE_TOLERANCE, 1.0, np.where(x < -TIE_TOLERANCE, 0.0, 0.5))


class LSQ(QLearningAgent):
    """LS-Q: argmax_i LS(a_i, b_i, sum_{j!=i} a_j, sum_{j!=i} b_j) over the state's actions.

    table=values: a_i = N_i p_i, b_i = N_i (1 - p_i), p from Q by ``normalize``;
    table=td_sign: a_i = W_i, b_i = L_i, each visit of (s, i) adding win_weight(x) to W
    and the rest to L, with x = r + gamma max Q[s'] - Q[s,i] (the TD error);
    table=advantage_sign: the same with x = r + gamma max Q[s'] - max_b Q[s,b].
    count=discounted: N (and W, L) <- (1 - alpha) (.) + this visit.
    selection=softmax: P(i) = exp(LS_i / tau) / sum_j exp(LS_j / tau) instead of argmax.
    Untried actions (N = 0) first, as always.
    """

    def __init__(self, cfg, n_trials, n_states, n_actions, reward_bounds, rngs):
        super().__init__(cfg, n_trials, n_states, n_actions, reward_bounds, rngs)
        self.discounted = self.cfg.count == "discounted"
        self.counted = self.cfg.table != "values"
        if self.counted:
            self.W = np.zeros_like(self.Q)  # wins of (s, a)
            self.L = np.zeros_like(self.Q)  # losses of (s, a)
        self.softmax = self.cfg.selection == "softmax"
        if self.softmax:
            self.tau = self.parameter("tau")[:, None]

    def count(self, s, a, rows=None):
        t, N = subset(self.trials, rows), self.N
        if self.discounted:
            # Bounded by 1/alpha: old visits fade, so LS keeps exploring a changing task.
            N[t, s, a] = (1 - subset(self.alpha, rows)) * N[t, s, a] + 1
        else:
            N[t, s, a] += 1

    def observe_target(self, s, a, target, rows=None):
        if not self.counted:
            return
        t = subset(self.trials, rows)
        if self.cfg.table == "td_sign":
            x = target - self.Q[t, s, a]
        else:
            x = target - self.Q[t, s].max(axis=1)
        win = win_weight(x)
        keep = (1 - subset(self.alpha, rows)) if self.discounted else 1.0
        self.W[t, s, a] = keep * self.W[t, s, a] + win
        self.L[t, s, a] = keep * self.L[t, s, a] + (1 - win)

    def table(self, s: np.ndarray, Q_s: np.ndarray, N_s: np.ndarray, rows=None):
        """Return the target's (a, b) [trials, actions] of every action in states ``s``."""
        if self.counted:
            t = subset(self.trials, rows)
            return self.W[t, s], self.L[t, s]
        p = self.p_of(s, Q_s, N_s, rows)
        return N_s * p, N_s * (1 - p)  # weighted "wins" and "losses" of action i

    def index(self, Q_s: np.ndarray, N_s: np.ndarray, level: np.ndarray | None = None, rows=None):
        """Return LS of every action [trials, actions] with table=values; nan where a row
        has N = 0 (``level``: the aspiration level [trials, 1], for normalize=aspiration)."""
        p = self.normalized(Q_s, level, rows)
        return self.ls_of(N_s * p, N_s * (1 - p))

    @staticmethod
    def ls_of(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Return LS(a_i, b_i, c_i, d_i) with the other actions pooled as the reference."""
        c = a.sum(axis=1, keepdims=True) - a  # the other actions, pooled
        d = b.sum(axis=1, keepdims=True) - b
        with np.errstate(invalid="ignore", divide="ignore"):
            return ls(a, b, c, d)

    def state_index(self, s: np.ndarray, rows=None) -> tuple[np.ndarray, np.ndarray]:
        """Return (LS [trials, actions], N [trials, actions]) in states ``s``."""
        t = subset(self.trials, rows)
        Q_s, N_s = self.Q[t, s], self.N[t, s]
        return self.ls_of(*self.table(s, Q_s, N_s, rows)), N_s

    def select(self, s, u, rows=None):
        if not self.softmax:
            return self.greedy(s, u[:, 0], rows)
        index, N_s = self.state_index(s, rows)
        return self.sampled(index, N_s, u, rows)

    def sampled(self, index: np.ndarray, N_s: np.ndarray, u: np.ndarray, rows=None):
        """Return selection=softmax's actions: an untried one where a row has one, else
        drawn with P(i) ~ exp(LS_i / tau) by the inverse CDF at ``u[:, 0]``."""
        untried = N_s == 0
        has_untried = untried.any(axis=1)
        index = np.where(has_untried[:, None], 0.0, index)  # nan there; not used
        weights = np.exp((index - index.max(axis=1, keepdims=True)) / subset(self.tau, rows))
        cumulative = np.cumsum(weights, axis=1)
        sampled = np.argmax(cumulative > u[:, :1] * cumulative[:, -1:], axis=1)
        sampled = np.minimum(sampled, self.n_actions - 1)
        return np.where(has_untried, choose_among(untried, u[:, 0]), sampled)

    def greedy(self, s, u, rows=None):
        index, N_s = self.state_index(s, rows)
        return untried_first(N_s, index, u)


class LSQReadings(LSQ):
    """LS-Q whose trials differ in their reading (``READING_OPTIONS``): one agent for the
    readings of a robustness study or a tuning group, so that a stack of them pays one
    agent's NumPy calls per step, not one per reading.

    Each option is a per-trial mask.  Every row is computed by the operations its own
    reading's ``LSQ`` does, elementwise (a reduction runs over one row's actions only), and
    the reading picks among them by ``np.where``, so each trial's numbers are the ones it
    gets alone, bit for bit (tests/test_td_learn.py).  The tables a reading does not use
    (W and L of a values reading, V of a reading without a running aspiration) are kept up
    to date for every trial and never read.
    """

    per_trial = PER_TRIAL + READING_OPTIONS

    def __init__(self, cfg, n_trials, n_states, n_actions, reward_bounds, rngs):
        super().__init__(cfg, n_trials, n_states, n_actions, reward_bounds, rngs)

        def rows(test) -> np.ndarray:
            return np.array([test(c) for c in self.cfgs], dtype=bool)

        self.per_state = rows(lambda c: c.normalize == "per_state")
        self.aspiration = rows(lambda c: c.normalize == "aspiration")
        self.running_rows = self.aspiration & rows(lambda c: c.aspiration == "running")
        self.discounted_rows = rows(lambda c: c.count == "discounted")
        self.td_sign = rows(lambda c: c.table == "td_sign")
        self.counted_rows = rows(lambda c: c.table != "values")
        self.softmax_rows = rows(lambda c: c.selection == "softmax")
        self.running = bool(self.running_rows.any())  # QLearningAgent.update keeps V then
        self.V = np.zeros((n_trials, n_states)) if self.running else None
        self.counted = bool(self.counted_rows.any())
        if self.counted:
            self.W, self.L = np.zeros_like(self.Q), np.zeros_like(self.Q)
        self.tau = self.parameter("tau")[:, None]

    def count(self, s, a, rows=None):
        t, N = subset(self.trials, rows), self.N
        old = N[t, s, a]
        fading = (1 - subset(self.alpha, rows)) * old + 1
        N[t, s, a] = np.where(subset(self.discounted_rows, rows), fading, old + 1)

    def observe_target(self, s, a, target, rows=None):
        if not self.counted:
            return
        t = subset(self.trials, rows)
        td_error = target - self.Q[t, s, a]
        advantage = target - self.Q[t, s].max(axis=1)
        win = win_weight(np.where(subset(self.td_sign, rows), td_error, advantage))
        keep = np.where(subset(self.discounted_rows, rows), 1 - subset(self.alpha, rows), 1.0)
        self.W[t, s, a] = keep * self.W[t, s, a] + win
        self.L[t, s, a] = keep * self.L[t, s, a] + (1 - win)

    def aspiration_level(self, s, Q_s, N_s, rows=None):
        visits = N_s.sum(axis=1, keepdims=True)
        weighted = (N_s * Q_s).sum(axis=1, keepdims=True)
        level = np.divide(weighted, visits, out=np.zeros_like(visits), where=visits > 0)
        if self.running:
            running = subset(self.running_rows, rows)[:, None]
            level = np.where(running, self.V[subset(self.trials, rows), s][:, None], level)
        return level

    def normalized(self, Q_s, level=None, rows=None):
        Q_lo, Q_hi = subset(self.Q_lo, rows)[:, None], subset(self.Q_hi, rows)[:, None]
        p = np.clip((Q_s - Q_lo) / (Q_hi - Q_lo), 0.0, 1.0)
        aspiration = subset(self.aspiration, rows)
        if aspiration.any():
            if level is None:
                raise ValueError("normalize='aspiration' needs the aspiration level")
            at_level = np.clip(0.5 + (Q_s - level) / (Q_hi - Q_lo), 0.0, 1.0)
            p = np.where(aspiration[:, None], at_level, p)
        per_state = subset(self.per_state, rows)
        if per_state.any():
            lo = Q_s.min(axis=1, keepdims=True)
            span = Q_s.max(axis=1, keepdims=True) - lo
            safe = np.where(span > 0, span, 1.0)
            p = np.where(per_state[:, None], np.where(span > 0, (Q_s - lo) / safe, 0.5), p)
        return p

    def p_of(self, s, Q_s, N_s, rows=None):
        aspiration = subset(self.aspiration, rows).any()
        level = self.aspiration_level(s, Q_s, N_s, rows) if aspiration else None
        return self.normalized(Q_s, level, rows)

    def table(self, s, Q_s, N_s, rows=None):
        p = self.p_of(s, Q_s, N_s, rows)
        a, b = N_s * p, N_s * (1 - p)
        counted = subset(self.counted_rows, rows)
        if counted.any():
            t = subset(self.trials, rows)
            a = np.where(counted[:, None], self.W[t, s], a)
            b = np.where(counted[:, None], self.L[t, s], b)
        return a, b

    def select(self, s, u, rows=None):
        index, N_s = self.state_index(s, rows)
        chosen = untried_first(N_s, index, u[:, 0])
        softmax = subset(self.softmax_rows, rows)
        if not softmax.any():
            return chosen
        return np.where(softmax, self.sampled(index, N_s, u, rows), chosen)


class UCBQ(QLearningAgent):
    """UCB-Q: argmax_i p_i + sqrt(ln n / n_i * min(1/4, V_i)), UCB1-Tuned on normalised Q
    (p by the ``normalize`` option, as LS-Q's; V_i from the targets normalised globally)."""

    def __init__(self, cfg, n_trials, n_states, n_actions, reward_bounds, rngs):
        super().__init__(cfg, n_trials, n_states, n_actions, reward_bounds, rngs)
        # Welford's running mean and sum of squared deviations of the normalised TD
        # targets y = (r + gamma max Q[s'] - Q_lo) / (Q_hi - Q_lo) of each (s, a).
        self.target_mean = np.zeros_like(self.Q)
        self.target_m2 = np.zeros_like(self.Q)

    def observe_target(self, s, a, target, rows=None):
        t = subset(self.trials, rows)
        n = self.N[t, s, a]
        Q_lo, Q_hi = subset(self.Q_lo, rows), subset(self.Q_hi, rows)
        y = (target - Q_lo) / (Q_hi - Q_lo)
        deviation = y - self.target_mean[t, s, a]
        self.target_mean[t, s, a] += deviation / n
        self.target_m2[t, s, a] += deviation * (y - self.target_mean[t, s, a])

    def index(
        self,
        Q_s: np.ndarray,
        N_s: np.ndarray,
        M2_s: np.ndarray,
        level: np.ndarray | None = None,
        rows: np.ndarray | None = None,
    ) -> np.ndarray:
        """Return UCB1-Tuned's index [trials, actions]; nan/inf where a row has N = 0
        (``level``: the aspiration level [trials, 1], for normalize=aspiration)."""
        p = self.normalized(Q_s, level, rows)
        n_i = N_s
        n = N_s.sum(axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            V = M2_s / n_i + np.sqrt(2 * np.log(n) / n_i)
            return p + np.sqrt(np.log(n) / n_i * np.minimum(0.25, V))

    def select(self, s, u, rows=None):
        return self.greedy(s, u[:, 0], rows)

    def greedy(self, s, u, rows=None):
        t = subset(self.trials, rows)
        Q_s, N_s = self.Q[t, s], self.N[t, s]
        aspiration = self.normalize == "aspiration"
        level = self.aspiration_level(s, Q_s, N_s, rows) if aspiration else None
        index = self.index(Q_s, N_s, self.target_m2[t, s], level, rows)
        return untried_first(N_s, index, u)


# Agent classes by option name (the names of lsq.td.config.SCHEMAS["agent"]).
AGENTS = {
    "q_egreedy": QEpsilonGreedy,
    "q_egreedy_decay": QDecayingEpsilon,
    "q_softmax": QSoftmax,
    "ls_q": LSQ,
    "ucb_q": UCBQ,
}


# Agent classes whose trials may differ in more than PER_TRIAL, by option name: the
# class make_agent builds for a group of such trials.
SEVERAL_OPTIONS = {"ls_q": LSQReadings}


def option_groups(cfgs: Sequence[QLearningConfig]) -> list[np.ndarray]:
    """Return the trials (indices into ``cfgs``) of each group that one agent can hold:
    the same class and options (``shared_options``; LS-Q's readings may differ,
    ``LSQReadings``), groups in the order of their first trial."""
    groups: dict[tuple, list[int]] = {}
    for i, c in enumerate(cfgs):
        several = SEVERAL_OPTIONS.get(c.name)
        per_trial = several.per_trial if several is not None else PER_TRIAL
        groups.setdefault((type(c), shared_options(c, per_trial)), []).append(i)
    return [np.asarray(members, dtype=np.int64) for members in groups.values()]


class StackedAgents:
    """Trials whose agents differ in options or class, as one agent.

    One sub-agent per group of trials one agent can hold (``option_groups``: the same
    class and options, LS-Q's readings apart), each owning a fixed set of the trials (its
    ``members``, in order).  ``act``, ``update`` and ``greedy`` hand each sub-agent the rows it owns
    (``rows``: None, every trial, or int indices) and put its results back in the order
    of the rows; a sub-agent none of whose trials takes the step is not called, and one
    all of whose trials take it gets ``rows=None``.  A trial's numbers are the ones it
    gets alone: it lives in one sub-agent, with its own Generator, and every sub-agent
    works elementwise over its trials.
    """

    def __init__(
        self,
        cfgs: Sequence[QLearningConfig],
        n_states: int,
        n_actions: int,
        reward_bounds: tuple[float, float],
        rngs: Sequence[np.random.Generator],
    ):
        if len(rngs) != len(cfgs):
            raise ValueError(f"need one Generator per trial: {len(rngs)} for {len(cfgs)} trials")
        self.members = option_groups(cfgs)
        self.agents = []
        for members in self.members:
            group, streams = [cfgs[i] for i in members], [rngs[i] for i in members]
            agent = make_agent(group, len(members), n_states, n_actions, reward_bounds, streams)
            self.agents.append(agent)
        self.n_trials, self.n_actions = len(cfgs), n_actions
        self.owner = np.empty(self.n_trials, dtype=np.int64)  # trial -> its sub-agent
        self.local = np.empty(self.n_trials, dtype=np.int64)  # trial -> its row there
        for k, members in enumerate(self.members):
            self.owner[members] = k
            self.local[members] = np.arange(len(members))

    def parts(self, rows: np.ndarray | None):
        """Yield (sub-agent, positions in the call's arrays, its rows) for every
        sub-agent owning some of ``rows`` (None: every trial)."""
        if rows is None:
            for agent, members in zip(self.agents, self.members, strict=True):
                yield agent, members, None
            return
        rows = np.asarray(rows)
        owner = self.owner[rows]
        for k, agent in enumerate(self.agents):
            at = np.flatnonzero(owner == k)
            if at.size == 0:
                continue
            local = self.local[rows[at]]
            whole = local.size == self.members[k].size and (local == np.arange(local.size)).all()
            yield agent, at, None if whole else local

    def route(self, rows: np.ndarray | None, call) -> np.ndarray:
        """Return the results of ``call(agent, at, its rows)`` of every part, in row order."""
        out = None
        for agent, at, local in self.parts(rows):
            result = call(agent, at, local)
            if out is None:
                out = np.empty(self.n_trials if rows is None else len(rows), result.dtype)
            out[at] = result
        return np.empty(0) if out is None else out  # None: no rows

    def act(self, s: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Return each trial's action in its state ``s`` (as ``QLearningAgent.act``)."""
        return self.route(rows, lambda agent, at, local: agent.act(s[at], local))

    def greedy(self, s: np.ndarray, u: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Return each trial's action without exploration (as ``QLearningAgent.greedy``)."""
        return self.route(rows, lambda agent, at, local: agent.greedy(s[at], u[at], local))

    def update(self, s, a, r, s_next, rows=None, terminal=None) -> np.ndarray:
        """Learn from one transition of each trial (as ``QLearningAgent.update``)."""

        def call(agent, at, local):
            done = None if terminal is None else terminal[at]
            return agent.update(s[at], a[at], r[at], s_next[at], local, done)

        return self.route(rows, call)


def make_agent(
    cfg: QLearningConfig | Sequence[QLearningConfig],
    n_trials: int,
    n_states: int,
    n_actions: int,
    reward_bounds: tuple[float, float],
    rngs: Sequence[np.random.Generator],
) -> QLearningAgent | StackedAgents:
    """Return the agent named by ``cfg.name`` for ``n_trials`` trials, one Generator each
    (``cfg``: one config for all trials, or one per trial; see ``per_trial_configs``);
    per-trial configs that differ in more than ``PER_TRIAL`` give a ``StackedAgents``."""
    if not isinstance(cfg, QLearningConfig):
        cfg = list(cfg)
        if len(cfg) != n_trials:
            raise ValueError(f"need one agent config per trial: {len(cfg)} for {n_trials} trials")
        if len(option_groups(cfg)) > 1:
            return StackedAgents(cfg, n_states, n_actions, reward_bounds, rngs)
    cfgs = per_trial_configs(cfg, n_trials, PER_TRIAL + READING_OPTIONS)
    name = cfgs[0].name
    if name not in AGENTS:
        raise ValueError(f"unknown agent {name!r}: expected one of {sorted(AGENTS)}")
    agent_class = AGENTS[name]
    if len({shared_options(c) for c in cfgs}) > 1:  # readings of one agent (option_groups)
        agent_class = SEVERAL_OPTIONS[name]
    return agent_class(cfg, n_trials, n_states, n_actions, reward_bounds, rngs)
