"""The tabular TD agents: each selection rule on hand-computed cases, the update, configs."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf
from scipy import stats

from lsq.td.agents import LSQ, UCBQ, QDecayingEpsilon, QEpsilonGreedy, QSoftmax, make_agent
from lsq.td.config import (
    SCHEMAS,
    LSQConfig,
    QDecayingEpsilonConfig,
    QEpsilonGreedyConfig,
    QSoftmaxConfig,
    UCBQConfig,
)
from lsq.validation import ConfigError

AGENT_YAML = Path(__file__).resolve().parent.parent / "config" / "hydra" / "agent"


def agent_for(cfg, n_trials=1, n_states=1, n_actions=3, bounds=(0.0, 1.0), seed=0):
    rngs = [np.random.default_rng([seed, i]) for i in range(n_trials)]
    return make_agent(cfg, n_trials, n_states, n_actions, bounds, rngs)


def choices(agent, steps, state=0):
    """Return the actions [steps, trials] of ``steps`` calls of act() in ``state``, no learning."""
    s = np.full(len(agent.trials), state)
    return np.array([agent.act(s) for _ in range(steps)])


# ---- epsilon-greedy -------------------------------------------------------------------


def test_epsilon_zero_is_greedy():
    agent = agent_for(QEpsilonGreedyConfig(epsilon=0.0))
    agent.Q[0, 0] = [0.2, 0.5, 0.1]  # the maximum is action 1
    assert set(choices(agent, 200).ravel()) == {1}


def test_greedy_ties_cover_every_maximum_and_nothing_else():
    agent = agent_for(QEpsilonGreedyConfig(epsilon=0.0), n_actions=4)
    agent.Q[0, 0] = [0.5, 0.2, 0.5, 0.5 - 1e-3]  # tied maxima: actions 0 and 2
    counts = np.bincount(choices(agent, 2000).ravel(), minlength=4)
    assert counts[1] == counts[3] == 0
    # Each tied maximum ~ Binomial(2000, 1/2): 1000 +- 22 (sd); 6 sd margins.
    assert abs(counts[0] - 1000) < 135 and abs(counts[2] - 1000) < 135


def test_values_equal_up_to_rounding_are_tied():
    agent = agent_for(QEpsilonGreedyConfig(epsilon=0.0))
    agent.Q[0, 0] = [0.1 + 0.2, 0.3, 0.0]  # 0.30000000000000004 vs 0.3
    assert set(choices(agent, 400).ravel()) == {0, 1}


def test_epsilon_one_is_uniform():
    agent = agent_for(QEpsilonGreedyConfig(epsilon=1.0), n_actions=4)
    agent.Q[0, 0] = [0.0, 9.0, 0.0, 0.0]
    counts = np.bincount(choices(agent, 4000).ravel(), minlength=4)
    assert stats.chisquare(counts).pvalue > 1e-4  # expected 1000 each


# ---- decaying epsilon (docs/design.md's worked example of a new agent) -----------------


def test_decaying_epsilon_halves_after_decay_visits_and_is_epsilon_when_unvisited():
    agent = agent_for(QDecayingEpsilonConfig(epsilon=0.4, decay_visits=10.0), n_states=2)
    agent.N[0, 1] = [3.0, 5.0, 2.0]  # state 1 visited 10 times, state 0 never
    np.testing.assert_array_equal(agent.exploration(np.array([0])), [0.4])
    np.testing.assert_array_equal(agent.exploration(np.array([1])), [0.2])


def test_decaying_epsilon_explores_less_in_a_visited_state():
    agent = agent_for(QDecayingEpsilonConfig(epsilon=1.0, decay_visits=1.0), n_actions=2)
    agent.Q[0, 0] = [1.0, 0.0]  # greedy: action 0
    agent.N[0, 0] = [99.0, 0.0]  # epsilon 1 * 1 / (1 + 99): a random action 1 in 100 steps
    # action 1 only when exploring (and then with probability 1/2): ~Binomial(4000, 0.005)
    assert choices(agent, 4000).sum() < 50


def test_decaying_epsilon_that_never_decays_chooses_as_epsilon_greedy():
    """k so large that k / (k + n) is 1.0 exactly: the same actions as q_egreedy."""
    plain = agent_for(QEpsilonGreedyConfig(epsilon=0.3), n_trials=3, n_states=4, seed=5)
    decay = agent_for(QDecayingEpsilonConfig(epsilon=0.3, decay_visits=1e300), 3, 4, seed=5)
    rng = np.random.default_rng(0)
    for _ in range(300):
        s = rng.integers(4, size=3)
        a = plain.act(s)
        np.testing.assert_array_equal(decay.act(s), a)
        r, s_next = rng.random(3), rng.integers(4, size=3)
        np.testing.assert_array_equal(plain.update(s, a, r, s_next), decay.update(s, a, r, s_next))


# ---- softmax --------------------------------------------------------------------------


def test_softmax_matches_boltzmann_probabilities():
    agent = agent_for(QSoftmaxConfig(tau=0.1))
    agent.Q[0, 0] = [0.0, 0.1, 0.2]
    # exp(Q/tau) = e^0, e^1, e^2 = 1, 2.71828, 7.38906; / 11.10734 = 0.09003, 0.24473, 0.66524
    expected = np.array([0.09003057, 0.24472847, 0.66524096])
    np.testing.assert_allclose(agent.probabilities(agent.Q[:, 0]), [expected], atol=1e-8)
    draws = 20000
    counts = np.bincount(choices(agent, draws).ravel(), minlength=3)
    assert stats.chisquare(counts, expected * draws).pvalue > 1e-4


def test_softmax_is_stable_for_large_values():
    agent = agent_for(QSoftmaxConfig(tau=0.01))
    agent.Q[0, 0] = [1e4, 1e4 + 0.01, 1e4 + 0.02]  # naive exp(Q/tau) = exp(1e6) overflows
    with np.errstate(all="raise"):
        p = agent.probabilities(agent.Q[:, 0])
        chosen = choices(agent, 100)
    np.testing.assert_allclose(p, [[0.09003057, 0.24472847, 0.66524096]], atol=1e-7)
    assert set(chosen.ravel()) <= {0, 1, 2}


# ---- greedy (evaluation) policies -----------------------------------------------------


@pytest.mark.parametrize(
    "cfg", [QEpsilonGreedyConfig(epsilon=1.0), QSoftmaxConfig(tau=100.0)], ids=str
)
def test_greedy_is_argmax_q_whatever_the_exploration(cfg):
    agent = agent_for(cfg, n_trials=2, n_actions=4)
    agent.Q[0, 0] = [0.2, 0.5, 0.1, 0.0]
    agent.Q[1, 0] = [0.3, 0.0, 0.3, 0.1]  # tied maxima 0 and 2: u picks which
    s = np.zeros(2, dtype=np.int64)
    assert agent.greedy(s, np.array([0.1, 0.1])).tolist() == [1, 0]
    assert agent.greedy(s, np.array([0.9, 0.9])).tolist() == [1, 2]
    # ... while select still explores (uniform for epsilon 1, near-uniform for tau 100)
    assert len(set(choices(agent, 200)[:, 0])) == 4


@pytest.mark.parametrize(
    "cfg",
    [LSQConfig(), UCBQConfig(), LSQConfig(normalize="aspiration"), LSQConfig(table="td_sign"),
     UCBQConfig(normalize="aspiration")],
    ids=["ls_q", "ucb_q", "ls_q_aspiration", "ls_q_td_sign", "ucb_q_aspiration"],
)  # fmt: skip
def test_ls_q_and_ucb_q_are_their_own_greedy_policy(cfg):
    agent = agent_for(cfg, n_trials=3, n_states=2, n_actions=3)
    agent.Q[:] = np.random.default_rng(0).random(agent.Q.shape)
    agent.N[:] = np.random.default_rng(1).integers(0, 4, agent.N.shape)
    if getattr(agent, "counted", False):
        agent.W[:] = agent.N * np.random.default_rng(2).random(agent.N.shape)
        agent.L[:] = agent.N - agent.W
    if isinstance(agent, UCBQ):
        agent.target_m2[:] = 0.01
    s = np.array([0, 1, 1])
    for u in (0.05, 0.5, 0.95):
        u_trials = np.full(3, u)
        assert agent.greedy(s, u_trials).tolist() == agent.select(s, u_trials[:, None]).tolist()


# ---- LS-Q -----------------------------------------------------------------------------


def test_ls_q_index_by_hand():
    # gamma 0.9, rewards in [0, 1]: Q_lo = 0, Q_hi = 10, so p = Q / 10 = [0.5, 0.25, 0].
    agent = agent_for(LSQConfig(gamma=0.9))
    Q_s = np.array([[5.0, 2.5, 0.0]])
    N_s = np.array([[2.0, 4.0, 2.0]])
    # a = N p = [1, 1, 0], b = N (1-p) = [1, 3, 2]; pooled others: c = [1, 1, 2], d = [5, 3, 4].
    # LS(1,1,1,5) = (1 + h(1,5)) / (2 + h(1,1) + h(1,5)) = (1 + 5/6) / (2 + 1/2 + 5/6) = 11/20
    # LS(1,3,1,3) = (1 + 3/2) / (4 + 1/2 + 3/2) = 5/12
    # LS(0,2,2,4) = (0 + 4/3) / (2 + 0 + 4/3) = 2/5
    np.testing.assert_allclose(agent.index(Q_s, N_s), [[11 / 20, 5 / 12, 2 / 5]], rtol=1e-12)
    agent.Q[0, 0], agent.N[0, 0] = Q_s[0], N_s[0]
    assert set(choices(agent, 50).ravel()) == {0}


def test_ls_q_per_state_normalisation():
    agent = agent_for(LSQConfig(normalize="per_state"))
    # The state's own min and max: p = (Q - 0) / (4 - 0).
    np.testing.assert_allclose(agent.normalized(np.array([[4.0, 2.0, 0.0]])), [[1, 0.5, 0]])
    np.testing.assert_allclose(agent.normalized(np.array([[3.0, 3.0, 3.0]])), [[0.5] * 3])


def test_ls_q_global_normalisation_clips():
    agent = agent_for(LSQConfig(gamma=0.5), bounds=(-1.0, 1.0))
    # Q_lo = -1/(1-0.5) = -2, Q_hi = 2: p = (Q + 2) / 4, clipped to [0, 1].
    np.testing.assert_allclose(
        agent.normalized(np.array([[-3.0, 0.0, 1.0, 5.0]])), [[0, 0.5, 0.75, 1]]
    )


@pytest.mark.parametrize("cfg", [LSQConfig(), UCBQConfig()], ids=["ls_q", "ucb_q"])
def test_untried_actions_first(cfg):
    agent = agent_for(cfg, n_actions=4)
    agent.Q[0, 0] = [9.0, 0.0, 9.0, 0.0]
    agent.N[0, 0] = [3.0, 0.0, 2.0, 0.0]  # untried: 1 and 3, whatever their values
    assert set(choices(agent, 400).ravel()) == {1, 3}


def test_discounted_count():
    agent = agent_for(LSQConfig(alpha=0.1, count="discounted"))
    s, a = np.array([0]), np.array([2])
    seen = []
    for _ in range(3):
        agent.update(s, a, np.array([0.0]), s)
        seen.append(agent.N[0, 0, 2])
    # N <- 0.9 N + 1: 0 -> 1 -> 1.9 -> 2.71
    np.testing.assert_allclose(seen, [1.0, 1.9, 2.71])


# ---- LS-Q's reconstructions (docs/ls_q.md) ----------------------------------------------


def test_ls_q_aspiration_visit_mean_by_hand():
    # gamma 0.9, rewards in [0, 1]: width Q_hi - Q_lo = 10.  Q = [5, 3, 1], N = [2, 1, 1]:
    # level = (2*5 + 3 + 1) / 4 = 3.5; p = 1/2 + (Q - 3.5) / 10 = [0.65, 0.45, 0.25].
    agent = agent_for(LSQConfig(gamma=0.9, normalize="aspiration"))
    agent.Q[0, 0], agent.N[0, 0] = [5.0, 3.0, 1.0], [2.0, 1.0, 1.0]
    s = np.array([0])
    level = agent.aspiration_level(s, agent.Q[:, 0], agent.N[:, 0])
    np.testing.assert_allclose(level, [[3.5]])
    np.testing.assert_allclose(agent.p_of(s, agent.Q[:, 0], agent.N[:, 0]), [[0.65, 0.45, 0.25]])
    # a = N p = [1.3, 0.45, 0.25], b = [0.7, 0.55, 0.75]; pooled c = [0.7, 1.55, 1.75],
    # d = [1.3, 1.45, 1.25].  LS_0 = (1.3 + h(0.7, 1.3)) / (2 + h(1.3, 0.7) + h(0.7, 1.3))
    # = (1.3 + 0.455) / (2 + 0.91) = 117/194; likewise LS_1 = 679/1398, LS_2 = 23/54.
    index, _ = agent.state_index(s)
    np.testing.assert_allclose(index, [[117 / 194, 679 / 1398, 23 / 54]], rtol=1e-12)
    # Clipping: a value 6 above the level (width 10) gives p = 1.1 -> 1.
    np.testing.assert_allclose(agent.normalized(np.array([[9.5, 3.5]]), np.array([[3.5]])),
                               [[1.0, 0.5]])  # fmt: skip


def test_ls_q_aspiration_moves_the_neutral_point_out_of_the_low_corner():
    # The case: learned Q of about 2 (p = 0.2 with global bounds).  Action 0 tried
    # 80 times (Q 2.1), action 1 once (Q 1.9).  Global: LS prefers the once-tried worse one;
    # aspiration (level = (80*2.1 + 1.9) / 81 = 2.0975): p = [0.50025, 0.48025], and LS
    # prefers the better, well-tried action.
    Q_s, N_s = np.array([[2.1, 1.9]]), np.array([[80.0, 1.0]])
    s = np.array([0])
    for normalize, best in [("global", 1), ("aspiration", 0)]:
        agent = agent_for(LSQConfig(normalize=normalize), n_actions=2)
        agent.Q[0, 0], agent.N[0, 0] = Q_s[0], N_s[0]
        assert agent.greedy(s, np.array([0.5])).tolist() == [best], normalize


def test_ls_q_running_aspiration_is_a_running_average_of_targets():
    agent = agent_for(LSQConfig(alpha=0.5, gamma=0.0, normalize="aspiration",
                                aspiration="running"), n_states=2, n_actions=2)  # fmt: skip
    s0, s1 = np.array([0]), np.array([1])
    # gamma 0: target = r.  V[0] <- V[0] + 0.5 (r - V[0]): 0 -> 0.5 -> 0.25 -> 0.625
    for r, expected in [(1.0, 0.5), (0.0, 0.25), (1.0, 0.625)]:
        agent.update(s0, np.array([1]), np.array([r]), s1)
        np.testing.assert_allclose(agent.V[0], [expected, 0.0])
    np.testing.assert_allclose(agent.aspiration_level(s0, agent.Q[:, 0], agent.N[:, 0]), [[0.625]])
    # Harmonic alpha: V[s] is the mean of the state's targets, over both actions.
    agent = agent_for(LSQConfig(gamma=0.0, alpha_schedule="harmonic", normalize="aspiration",
                                aspiration="running"), n_actions=2)  # fmt: skip
    for a, r in [(0, 1.0), (1, 0.0), (1, 0.0), (0, 1.0), (0, 1.0)]:
        agent.update(s0, np.array([a]), np.array([r]), s0)
    np.testing.assert_allclose(agent.V[0, 0], 3 / 5)


def test_ls_q_td_sign_table_by_hand():
    agent = agent_for(LSQConfig(alpha=0.5, gamma=0.0, table="td_sign"), n_actions=2)
    s, a = np.array([0]), np.array([0])
    # Q[0,0]: 0 -> 0.5 -> 0.25 -> 0.25.  TD errors r - Q: 1 (win), -0.5 (loss), 0 (a tie:
    # half a win, half a loss).
    for r in (1.0, 0.0, 0.25):
        agent.update(s, a, np.array([r]), s)
    np.testing.assert_allclose([agent.W[0, 0, 0], agent.L[0, 0, 0]], [1.5, 1.5])
    np.testing.assert_allclose(agent.Q[0, 0, 0], 0.25)
    assert agent.N[0, 0, 0] == 3 and agent.W[0, 0, 1] == agent.L[0, 0, 1] == 0
    # LS runs on (W, L): a = [1.5, 2], b = [1.5, 0] (action 1 given two wins by hand);
    # LS_0 = LS(1.5, 1.5, 2, 0) = (1.5 + 0) / (3 + h(1.5, 2) + 0) = 1.5 / (3 + 6/7) = 7/18
    # LS_1 = LS(2, 0, 1.5, 1.5) = (2 + 0) / (2 + 6/7) = 7/10
    agent.W[0, 0, 1], agent.N[0, 0, 1] = 2.0, 2.0
    index, _ = agent.state_index(s)
    np.testing.assert_allclose(index, [[7 / 18, 7 / 10]], rtol=1e-12)


def test_ls_q_advantage_sign_compares_with_the_states_best_value():
    # Q[s] = [0.5, 0.8]; r = 0.6 on action 0, gamma 0.  TD error 0.6 - 0.5 > 0 (a win for
    # td_sign), advantage 0.6 - max Q[s] = -0.2 < 0 (a loss for advantage_sign).
    for table, win in [("td_sign", 1.0), ("advantage_sign", 0.0)]:
        agent = agent_for(LSQConfig(gamma=0.0, table=table), n_actions=2)
        agent.Q[0, 0] = [0.5, 0.8]
        agent.update(np.array([0]), np.array([0]), np.array([0.6]), np.array([0]))
        assert (agent.W[0, 0, 0], agent.L[0, 0, 0]) == (win, 1 - win), table


def test_ls_q_counted_tables_are_discounted_with_the_counts():
    agent = agent_for(LSQConfig(alpha=0.1, gamma=0.0, table="td_sign", count="discounted"))
    s, a = np.array([0]), np.array([2])
    # Rewards 1, 1, 0 from Q = 0: TD errors 1, 0.9, -0.19: win, win, loss.
    # W: 0 -> 1 -> 1.9 -> 1.71; L: 0 -> 0 -> 0 -> 1; N = W + L: 1, 1.9, 2.71.
    for r in (1.0, 1.0, 0.0):
        agent.update(s, a, np.array([r]), s)
    np.testing.assert_allclose([agent.W[0, 0, 2], agent.L[0, 0, 2]], [1.71, 1.0])
    np.testing.assert_allclose(agent.N[0, 0, 2], 2.71)


def test_ls_q_softmax_selection_draws_boltzmann_on_ls():
    # The LS values of test_ls_q_index_by_hand, [11/20, 5/12, 2/5], at tau 0.1:
    # exp(LS / 0.1) = e^5.5, e^4.1667, e^4 -> probabilities [0.67262, 0.17730, 0.15008].
    agent = agent_for(LSQConfig(gamma=0.9, selection="softmax", tau=0.1))
    agent.Q[0, 0], agent.N[0, 0] = [5.0, 2.5, 0.0], [2.0, 4.0, 2.0]
    expected = np.array([0.67261831, 0.17730026, 0.15008143])
    draws = 20000
    counts = np.bincount(choices(agent, draws).ravel(), minlength=3)
    assert stats.chisquare(counts, expected * draws).pvalue > 1e-4
    # ... while its greedy policy is argmax LS.
    s = np.array([0])
    assert {agent.greedy(s, np.array([u]))[0] for u in (0.01, 0.5, 0.99)} == {0}


@pytest.mark.parametrize(
    "cfg",
    [LSQConfig(selection="softmax"), LSQConfig(table="td_sign"),
     LSQConfig(normalize="aspiration", aspiration="running")],
    ids=["softmax", "td_sign", "running"],
)  # fmt: skip
def test_untried_actions_first_in_every_reconstruction(cfg):
    agent = agent_for(cfg, n_actions=4)
    agent.Q[0, 0] = [9.0, 0.0, 9.0, 0.0]
    agent.N[0, 0] = [3.0, 0.0, 2.0, 0.0]
    if agent.counted:
        agent.W[0, 0], agent.L[0, 0] = [3.0, 0, 1.0, 0], [0, 0, 1.0, 0]
    assert set(choices(agent, 400).ravel()) == {1, 3}


VARIANTS = {
    "global": LSQConfig(),
    "per_state_discounted": LSQConfig(normalize="per_state", count="discounted"),
    "aspiration": LSQConfig(normalize="aspiration"),
    "aspiration_running": LSQConfig(normalize="aspiration", aspiration="running"),
    "td_sign": LSQConfig(table="td_sign"),
    "advantage_sign_discounted": LSQConfig(table="advantage_sign", count="discounted"),
    "softmax": LSQConfig(selection="softmax"),
    "ucb_per_state": UCBQConfig(normalize="per_state"),
    "ucb_aspiration": UCBQConfig(normalize="aspiration"),
}


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_a_variants_trial_is_the_same_alone_or_stacked(name):
    """Stacking: trials of one agent with their own alpha, gamma and tau choose what each
    chooses alone (every operation is elementwise over trials)."""
    from dataclasses import replace

    base = VARIANTS[name]
    params = [dict(alpha=0.3, gamma=0.8, tau=0.05), dict(alpha=0.1, gamma=0.9, tau=0.2),
              dict(alpha=0.05, gamma=0.95, tau=0.1)]  # fmt: skip
    if isinstance(base, UCBQConfig):
        params = [{k: v for k, v in p.items() if k != "tau"} for p in params]
    cfgs = [replace(base, **p) for p in params]

    def run(trial_cfgs, trial_seeds):
        rngs = [np.random.default_rng(seed) for seed in trial_seeds]
        agent = make_agent(trial_cfgs, len(rngs), 4, 3, (0, 1), rngs)
        s, picked = np.zeros(len(rngs), int), []
        for step in range(1500):  # crosses the uniform blocks' boundaries
            a = agent.act(s)
            s_next = (s + a + step) % 4
            agent.update(s, a, ((a == 1) * 0.7 + (s == 3) * 0.3).astype(float), s_next)
            picked.append(a)
            s = s_next
        return np.array(picked)

    chunk = run(cfgs, [3, 7, 11])
    for i, seed in enumerate([3, 7, 11]):
        np.testing.assert_array_equal(run([cfgs[i]], [seed])[:, 0], chunk[:, i], err_msg=str(i))
    assert len(np.unique(chunk)) == 3  # it did choose


# ---- UCB-Q ----------------------------------------------------------------------------


def test_ucb_q_index_by_hand():
    agent = agent_for(UCBQConfig(gamma=0.9), n_actions=2)
    Q_s = np.array([[5.0, 4.9]])  # p = Q / 10 = [0.5, 0.49]
    N_s = np.array([[1000.0, 1000.0]])  # n = 2000, ln n = 7.600902
    M2_s = np.array([[10.0, 200.0]])  # variances of the targets: 0.01 and 0.2
    # V_i = var_i + sqrt(2 ln n / n_i) = var_i + 0.123296 -> 0.133296 and 0.323296
    # bonus_i = sqrt(ln n / n_i * min(1/4, V_i)) -> sqrt(0.0076009 * 0.133296) = 0.031830
    #                                           and sqrt(0.0076009 * 0.25) = 0.043592
    index = agent.index(Q_s, N_s, M2_s)
    np.testing.assert_allclose(index, [[0.5 + 0.0318303, 0.49 + 0.0435916]], atol=1e-7)
    agent.Q[0, 0], agent.N[0, 0], agent.target_m2[0, 0] = Q_s[0], N_s[0], M2_s[0]
    assert set(choices(agent, 20).ravel()) == {1}  # the more variable action wins


def test_ucb_q_tracks_the_variance_of_normalised_targets():
    agent = agent_for(UCBQConfig(gamma=0.0), n_states=2, n_actions=2)
    rewards = [0.2, 0.9, 0.4, 0.4, 1.0]
    for r in rewards:
        # gamma 0: target = r, bounds [0, 1]: the normalised target is r itself.
        agent.update(np.array([0]), np.array([1]), np.array([r]), np.array([1]))
    assert agent.N[0, 0, 1] == 5
    np.testing.assert_allclose(agent.target_mean[0, 0, 1], np.mean(rewards))
    np.testing.assert_allclose(agent.target_m2[0, 0, 1] / 5, np.var(rewards))


@pytest.mark.parametrize(
    ("normalize", "expected"),
    # Q = [4, 2], N = [3, 1], gamma 0.9 (width 10).  global: p = Q / 10 = [0.4, 0.2];
    # per_state: (Q - 2) / (4 - 2) = [1, 0]; aspiration: level (12 + 2) / 4 = 3.5,
    # p = 1/2 + (Q - 3.5) / 10 = [0.55, 0.35].
    [("global", [0.4, 0.2]), ("per_state", [1.0, 0.0]), ("aspiration", [0.55, 0.35])],
)
def test_ucb_q_normalisation_options(normalize, expected):
    agent = agent_for(UCBQConfig(gamma=0.9, normalize=normalize), n_actions=2)
    agent.Q[0, 0], agent.N[0, 0] = [4.0, 2.0], [3.0, 1.0]
    s, M2_s = np.array([0]), np.array([[0.0, 0.0]])
    # The bonus does not depend on the normalisation: n = 4, ln 4 = 1.386294;
    # V_i = 0 + sqrt(2 ln 4 / n_i) = [0.961, 1.665] -> min(1/4, V) = 1/4 for both;
    # bonus_i = sqrt(ln 4 / n_i / 4) = [0.339889, 0.588705].
    bonus = np.array([0.339889, 0.588705])
    level = agent.aspiration_level(s, agent.Q[:, 0], agent.N[:, 0])
    index = agent.index(agent.Q[:, 0], agent.N[:, 0], M2_s, level)
    np.testing.assert_allclose(index, [np.add(expected, bonus)], atol=1e-6)


# ---- the update, shared by all ---------------------------------------------------------


@pytest.mark.parametrize(
    "cfg",
    [QEpsilonGreedyConfig(gamma=0.9), QSoftmaxConfig(gamma=0.9), LSQConfig(gamma=0.9),
     UCBQConfig(gamma=0.9)],
    ids=str,
)  # fmt: skip
def test_q_learning_update_by_hand(cfg):
    agent = agent_for(cfg, n_states=3, n_actions=2)
    agent.Q[0, 0, 1] = 0.5
    agent.Q[0, 2] = [1.0, 2.0]
    # target = r + gamma max Q[s'] = 1 + 0.9 * 2 = 2.8; delta = 0.1 (2.8 - 0.5) = 0.23
    change = agent.update(np.array([0]), np.array([1]), np.array([1.0]), np.array([2]))
    np.testing.assert_allclose(change, [0.23])
    np.testing.assert_allclose(agent.Q[0, 0, 1], 0.73)
    assert agent.N[0, 0, 1] == 1 and agent.N.sum() == 1
    assert agent.Q[0, 2].tolist() == [1.0, 2.0]  # only Q[s, a] moves


def test_harmonic_alpha_gives_the_sample_mean():
    agent = agent_for(QEpsilonGreedyConfig(gamma=0.0, alpha_schedule="harmonic"))
    rewards = [1.0, 0.0, 0.0, 1.0, 1.0]
    for r in rewards:
        agent.update(np.array([0]), np.array([0]), np.array([r]), np.array([0]))
    np.testing.assert_allclose(agent.Q[0, 0, 0], 3 / 5)


def test_update_is_per_trial():
    agent = agent_for(QEpsilonGreedyConfig(alpha=1.0, gamma=0.0), n_trials=3, n_states=2)
    agent.update(
        np.array([0, 1, 0]), np.array([2, 0, 2]), np.array([0.1, 0.2, 0.3]), np.zeros(3, int)
    )
    assert agent.Q[0, 0, 2] == 0.1 and agent.Q[1, 1, 0] == 0.2 and agent.Q[2, 0, 2] == 0.3
    assert np.count_nonzero(agent.Q) == 3


def test_a_trial_chooses_the_same_alone_or_in_a_chunk():
    def run(trial_seeds):
        rngs = [np.random.default_rng(seed) for seed in trial_seeds]
        agent = make_agent(QEpsilonGreedyConfig(epsilon=0.5), len(rngs), 4, 3, (0, 1), rngs)
        s, picked = np.zeros(len(rngs), int), []
        for step in range(3000):  # crosses the uniform blocks' boundaries
            a = agent.act(s)
            s_next = (s + a + step) % 4
            agent.update(s, a, (a == 1).astype(float), s_next)
            picked.append(a)
            s = s_next
        return np.array(picked)

    alone = run([7])
    chunk = run([3, 7, 11])
    np.testing.assert_array_equal(alone[:, 0], chunk[:, 1])


# ---- configs --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("make", "key"),
    [
        (
            lambda: QEpsilonGreedyConfig(gamma=1.0),
            "agent.gamma=1.0 is out of range: must be in [0, 1)",
        ),
        (lambda: QEpsilonGreedyConfig(alpha=0.0), "agent.alpha=0.0 is out of range"),
        (lambda: QEpsilonGreedyConfig(epsilon=1.5), "agent.epsilon=1.5"),
        (lambda: QSoftmaxConfig(tau=0.0), "agent.tau=0.0"),
        (lambda: QDecayingEpsilonConfig(decay_visits=0.0), "agent.decay_visits=0.0"),
        (lambda: LSQConfig(normalize="local"), "agent.normalize='local'"),
        (lambda: LSQConfig(count="decay"), "agent.count='decay'"),
        (lambda: LSQConfig(reference="best_other"), "agent.reference='best_other'"),
        (lambda: UCBQConfig(alpha_schedule="1/n"), "agent.alpha_schedule='1/n'"),
        (lambda: LSQConfig(count="discounted", alpha_schedule="harmonic"), "agent.count"),
        (lambda: LSQConfig(normalize="reference"), "agent.normalize='reference'"),
        (lambda: LSQConfig(aspiration="fixed"), "agent.aspiration='fixed'"),
        (lambda: LSQConfig(table="counts"), "agent.table='counts'"),
        (lambda: LSQConfig(selection="greedy"), "agent.selection='greedy'"),
        (lambda: LSQConfig(tau=0.0), "agent.tau=0.0"),
        (lambda: LSQConfig(table="td_sign", normalize="per_state"), "agent.normalize"),
        (lambda: UCBQConfig(normalize="ranks"), "agent.normalize='ranks'"),
    ],
)
def test_config_errors_name_the_key(make, key):
    with pytest.raises(ConfigError) as error:
        make()
    assert key in str(error.value)


def test_unknown_agent_name():
    with pytest.raises(ValueError, match="unknown agent 'q_lambda'"):
        make_agent(
            QEpsilonGreedyConfig(name="q_lambda"), 1, 1, 2, (0, 1), [np.random.default_rng()]
        )


@pytest.mark.parametrize("option", sorted(SCHEMAS["agent"]))
def test_yaml_sets_every_field_to_the_schema_default(option):
    schema = SCHEMAS["agent"][option]
    yaml = OmegaConf.load(AGENT_YAML / f"{option}.yaml")
    assert list(yaml.defaults) == [f"base_{option}", "_self_"]
    values = {k: v for k, v in OmegaConf.to_container(yaml).items() if k != "defaults"}
    assert values == {f.name: getattr(schema(), f.name) for f in fields(schema)}


def test_agent_classes_match_their_configs():
    for option, cls in [
        ("q_egreedy", QEpsilonGreedy),
        ("q_egreedy_decay", QDecayingEpsilon),
        ("q_softmax", QSoftmax),
        ("ls_q", LSQ),
        ("ucb_q", UCBQ),
    ]:
        assert isinstance(agent_for(SCHEMAS["agent"][option]()), cls)


# ---- the reduction property (docs/methods.md section 3) ------------------------------------


# (LS-Q's options, the LS bandit agent's options) that make the same agent on one state.
REDUCTIONS = {
    "published": ({}, {}),
    # normalize=aspiration on one state with 1/N steps: level = sum N Q / sum N = the mean
    # reward so far, either way it is kept; width 1 with gamma 0 and bounds [0, 1].
    "aspiration_visit_mean": ({"normalize": "aspiration"}, {"aspiration": "mean"}),
    "aspiration_running": (
        {"normalize": "aspiration", "aspiration": "running"},
        {"aspiration": "mean"},
    ),
}


@pytest.mark.parametrize("reduction", sorted(REDUCTIONS))
@pytest.mark.parametrize("probs", [[0.6, 0.4], [0.9, 0.8], [0.5, 0.5], [0.2, 0.1, 0.15]], ids=str)
def test_ls_q_on_one_state_is_the_ls_bandit(probs, reduction):
    """One state, gamma 0, alpha = 1/N, 0/1 rewards, bounds [0, 1]: LS-Q makes exactly the
    LS bandit agent's choices, fed the same reward table and the same AGENT streams.

    Rewards follow lsq.bandits.simulate's convention (a pull of arm i at step t wins iff
    the TASK stream's U[t, i] < p_i); the bandit agent is lsq.bandits.agents.LS, which
    spends one uniform per step, as LS-Q does.  Q is then the running mean S/n, so
    a = N p = S and b = F up to rounding, which TIE_TOLERANCE absorbs.
    """
    from lsq.bandits.agents import make_agent as make_bandit_agent
    from lsq.bandits.config import LSConfig
    from lsq.seeding import AGENT, TASK, stream, trial_seeds

    steps, K = 400, len(probs)
    seeds = trial_seeds(2024, 0, 16)
    won = np.stack([stream(seed, TASK).random((steps, K)) for seed in seeds]) < np.array(probs)
    ls_q_options, bandit_options = REDUCTIONS[reduction]
    bandit = make_bandit_agent(LSConfig(**bandit_options), len(seeds), K)
    bandit_u = np.stack([stream(seed, AGENT).random((steps, 1)) for seed in seeds])
    ls_q = make_agent(
        LSQConfig(gamma=0.0, alpha_schedule="harmonic", **ls_q_options),
        len(seeds), 1, K, (0.0, 1.0), [stream(seed, AGENT) for seed in seeds],
    )  # fmt: skip
    rows, s = np.arange(len(seeds)), np.zeros(len(seeds), dtype=np.int64)
    arms = []
    for t in range(steps):
        arm = bandit.select(t, bandit_u[:, t])
        action = ls_q.act(s)
        np.testing.assert_array_equal(action, arm, err_msg=f"step {t}")
        reward = won[rows, t, arm]
        bandit.update(arm, reward)
        ls_q.update(s, action, reward.astype(np.float64), s)
        arms.append(arm)
    # Not only the forced first K pulls: the agents switched arms later on too.
    switches = (np.diff(np.array(arms[K:]), axis=0) != 0).sum()
    assert switches >= 5, switches
    np.testing.assert_allclose(ls_q.N[:, 0], bandit.n)


def test_every_config_option_has_an_agent():
    from lsq.td.agents import AGENTS

    assert set(AGENTS) == set(SCHEMAS["agent"])


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["agent=ls_q", "agent.table=counts"], "agent.table='counts'"),
        (["agent=ls_q", "agent.normalize=reference"], "agent.normalize='reference'"),
        (["agent=ls_q", "agent.selection=greedy"], "agent.selection='greedy'"),
        (["agent=ucb_q", "agent.aspiration=fixed"], "agent.aspiration='fixed'"),
        (["agent=ls_q", "agent.tabel=values"], "tabel"),  # a mistyped key
    ],
)
def test_unknown_reconstruction_options_are_refused_naming_the_key(overrides, message):
    """What the plan does before any job: compose the trial config, build its objects."""
    from lsq.run.config import compose, to_trial

    with pytest.raises(Exception) as error:  # ConfigError, or Hydra's for a mistyped key
        to_trial(compose(["task=giant_swing", *overrides]))
    assert message in str(error.value)


def test_ucb_q_aspiration_reading_is_global_shifted_so_it_acts_the_same():
    # Within a state the aspiration mapping is the global one shifted by a constant, and
    # UCB1-Tuned's argmax (mean, and variance of p) is shift-invariant: the two readings
    # act alike, so a tuning grid must not count them as two configurations.
    rng = np.random.default_rng(5)
    agents = [agent_for(UCBQConfig(normalize=n), n_trials=4, n_states=3, n_actions=3)
              for n in ("global", "aspiration")]  # fmt: skip
    s = rng.integers(3, size=4)
    for _ in range(300):
        actions = [agent.act(s) for agent in agents]
        np.testing.assert_array_equal(actions[0], actions[1])
        r, s_next = rng.random(4), rng.integers(3, size=4)
        for agent in agents:
            agent.update(s, actions[0], r, s_next)
        s = s_next
