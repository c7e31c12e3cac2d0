"""Each bandit agent's selection rule on hand-computed cases, and the config checks."""

import math

import numpy as np
import pytest
from scipy.special import betaincinv

from lsq.bandits.agents import argmax_random_tie, make_agent, try_untried
from lsq.bandits.config import (
    BanditTaskConfig,
    EpsilonGreedyConfig,
    LSConfig,
    QBanditConfig,
    ThompsonConfig,
    UCB1TunedConfig,
)
from lsq.validation import ConfigError

RUNS = 4000


def agent_with(cfg, S, F, runs=1, Q=None):
    """Return the agent of ``cfg`` whose every run holds successes S and failures F."""
    agent = make_agent(cfg, runs, len(S), gap=np.full(runs, 0.2))
    if hasattr(agent, "S"):
        agent.S[:] = S
        agent.F[:] = F
    else:
        agent.n[:] = np.add(S, F)
        agent.Q[:] = Q
    return agent


def uniforms(runs, columns, seed=0):
    return np.random.default_rng(seed).random((runs, columns))


def test_ties_go_to_every_maximum_equally_and_never_elsewhere():
    values = np.tile([1.0, 3.0, 3.0, 0.0], (RUNS, 1))
    u = uniforms(RUNS, 1)[:, 0]
    arm = argmax_random_tie(values, u)
    # two maxima (arms 1, 2): u < 1/2 picks the first, u >= 1/2 the second
    np.testing.assert_array_equal(arm, np.where(u < 0.5, 1, 2))
    assert 0.45 < np.mean(arm == 1) < 0.55


@pytest.mark.parametrize(
    "cfg",
    [
        LSConfig(),
        UCB1TunedConfig(),
        EpsilonGreedyConfig(),
        QBanditConfig(),
        QBanditConfig(selection="softmax"),
        ThompsonConfig(),
    ],
)
def test_untried_arms_come_first_uniformly_among_them(cfg):
    # K = 4 after two pulls, of arms 0 and 2 (arm 0 won): arms 1 and 3 are untried
    agent = agent_with(cfg, [1.0, 0, 0, 0], [0, 0, 1.0, 0], runs=RUNS, Q=[0.1, 0, 0, 0])
    arm = agent.select(2, uniforms(RUNS, agent.uniforms_per_step))
    assert set(np.unique(arm)) == {1, 3}
    assert 0.45 < np.mean(arm == 1) < 0.55


def test_ls_prefers_the_well_sampled_arm_to_a_lucky_single_win():
    # arm 0: 1 win in 1 pull; arm 1: 60 wins, 40 losses.  By hand (docs/methods.md vectors):
    # LS_0 = LS(1, 0, 60, 40) = (1 + 0) / (1 + 0 + 60/61 + 0) = 0.5041
    # LS_1 = LS(60, 40, 1, 0) = (60 + 0) / (100 + 60/61 + 0) = 0.5942  -> arm 1
    # (greedy on the means would pick arm 0: 1.0 > 0.6)
    agent = agent_with(LSConfig(), [1.0, 60.0], [0.0, 40.0])
    assert agent.select(101, uniforms(1, 1)).tolist() == [1]


def test_ls_pools_the_other_arms_as_its_reference():
    # S = (3, 1, 0), F = (1, 1, 2).  By hand, c, d = the other arms' sums:
    # arm 0: a=3 b=1 c=1 d=3: h(b,d)=3/4, h(a,c)=3/4, LS=(3.75)/(4+1.5)=0.682
    # arm 1: a=1 b=1 c=3 d=3: h(b,d)=3/4, h(a,c)=3/4, LS=(1.75)/(2+1.5)=0.5
    # arm 2: a=0 b=2 c=4 d=2: h(b,d)=1,   h(a,c)=0,   LS=1/(2+1)=0.333   -> arm 0
    agent = agent_with(LSConfig(), [3.0, 1.0, 0.0], [1.0, 1.0, 2.0])
    assert agent.select(8, uniforms(1, 1)).tolist() == [0]


def test_ls_best_other_reference_is_the_other_arm_with_the_highest_mean():
    # S = (0, 0, 1), F = (1, 3, 3); means (0, 0, 0.25).  best_other, by hand:
    # arm 0 vs arm 2 (1, 3): h(1,3)=3/4, h(0,1)=0;  LS = 0.75 / (1 + 0.75)   = 0.429
    # arm 1 vs arm 2 (1, 3): h(3,3)=3/2, h(0,1)=0;  LS = 1.5 / (3 + 1.5)     = 0.333
    # arm 2 vs arm 0 (0, 1) (tied with arm 1, lower index): h(3,1)=3/4, h(1,0)=0;
    #                                                LS = 1.75 / (4 + 0.75)  = 0.368 -> arm 0
    # the pool reference instead gives arm 2: LS(1, 3, 0, 4) = (1 + 12/7) / (4 + 12/7) = 0.475
    # against arm 0's LS(0, 1, 1, 6) = (6/7) / (1 + 6/7) = 0.462
    S, F = [0.0, 0.0, 1.0], [1.0, 3.0, 3.0]
    best_other = agent_with(LSConfig(reference="best_other"), S, F)
    assert best_other.select(8, uniforms(1, 1)).tolist() == [0]
    assert agent_with(LSConfig(), S, F).select(8, uniforms(1, 1)).tolist() == [2]


def test_ls_aspiration_moves_the_neutral_point_to_the_mean_reward():
    # Both arms below 1/2: arm 0 won 25 of 100, arm 1 none of 2.  The published LS:
    # LS(25, 75, 0, 2) = (25 + h(75, 2)) / (100 + 0 + h(75, 2)) = 26.948/101.948 = 0.2643
    # LS(0, 2, 25, 75) = h(2, 75) / (2 + h(2, 75)) = 1.948/3.948 = 0.4934 -> arm 1 (explores)
    # aspiration=mean: m = 25/102; p = 1/2 + S/n - m = [0.504902, 0.254902];
    # a = n p = [50.4902, 0.509804], b = n (1 - p) = [49.5098, 1.490196];
    # LS_0 = (50.4902 + h(49.5098, 1.490196)) / (100 + h(50.4902, 0.509804) + 1.44667)
    #      = 51.93687 / 101.95138 = 0.50943;  LS_1 = 1.95647 / 3.95138 = 0.49513 -> arm 0
    S, F = [25.0, 0.0], [75.0, 2.0]
    assert agent_with(LSConfig(), S, F).select(102, uniforms(1, 1)).tolist() == [1]
    agent = agent_with(LSConfig(aspiration="mean"), S, F)
    assert agent.select(102, uniforms(1, 1)).tolist() == [0]


def test_ls_aspiration_ties_equal_tables_within_rounding():
    # Every arm at the mean (p = 1/2) gives LS = 1/2 in exact arithmetic, whatever the
    # counts; rounding must not decide: both arms are chosen, each about half the time.
    agent = agent_with(LSConfig(aspiration="mean"), [0.0, 0.0], [1.0, 2.0], runs=RUNS)
    arm = agent.select(3, uniforms(RUNS, 1))
    assert 0.45 < np.mean(arm == 0) < 0.55


def test_ucb1_tuned_explores_the_less_tried_arm():
    # arm 0: 1 win in 2 pulls; arm 1: 30 wins in 50; t = 52, ln t = 3.951.
    # arm 0: V = 0.5 - 0.25 + sqrt(2 ln t / 2) = 2.24 -> 1/4; 0.5 + sqrt(3.951/2/4) = 1.203
    # arm 1: V = 0.6 - 0.36 + sqrt(2 ln t / 50) = 0.64 -> 1/4; 0.6 + sqrt(3.951/50/4) = 0.741
    agent = agent_with(UCB1TunedConfig(), [1.0, 30.0], [1.0, 20.0])
    assert agent.select(52, uniforms(1, 1)).tolist() == [0]
    assert 0.5 + math.sqrt(math.log(52) / 2 / 4) == pytest.approx(1.2028, abs=1e-4)


def test_epsilon_greedy_explores_below_epsilon_and_is_greedy_above():
    # means (0.5, 1, 0): greedy is arm 1; exploring with u1 = 0.7 picks floor(0.7 * 3) = 2
    agent = agent_with(EpsilonGreedyConfig(epsilon=0.1), [1.0, 2.0, 0.0], [1.0, 0.0, 2.0], 2)
    u = np.array([[0.05, 0.7], [0.5, 0.7]])
    assert agent.select(6, u).tolist() == [2, 1]


def test_epsilon_greedy_explores_about_epsilon_of_the_time():
    agent = agent_with(EpsilonGreedyConfig(epsilon=0.2), [1.0, 2.0], [1.0, 0.0], RUNS)
    arm = agent.select(4, uniforms(RUNS, 2))
    # arm 0 only when exploring (probability 0.2) and then half the time: 0.1
    assert 0.08 < np.mean(arm == 0) < 0.12


def test_decaying_epsilon_follows_auer_et_al():
    cfg = EpsilonGreedyConfig(schedule="decaying", c=0.15, d=0.2)
    agent = agent_with(cfg, [0.0, 0.0], [0.0, 0.0])
    # epsilon_t = min(1, c K / (d^2 t)) at pull t = 100: 0.15 * 2 / (0.04 * 100) = 0.075
    assert agent.epsilon(99) == pytest.approx([0.075])
    # at pull t = 1: 0.3 / 0.04 = 7.5, capped at 1
    assert agent.epsilon(0) == pytest.approx([1.0])


def test_decaying_epsilon_without_d_uses_each_runs_true_gap():
    agent = make_agent(EpsilonGreedyConfig(schedule="decaying"), 2, 2, gap=np.array([0.1, 0.5]))
    # 0.3 / (0.01 * 100) = 0.3 and 0.3 / (0.25 * 100) = 0.012
    np.testing.assert_allclose(agent.epsilon(99), [0.3, 0.012])


def test_q_bandit_epsilon_greedy_is_greedy_on_q():
    agent = agent_with(QBanditConfig(), [1.0, 1.0], [1.0, 1.0], Q=[0.2, 0.5])
    assert agent.select(4, np.array([[0.5, 0.3]])).tolist() == [1]


def test_q_bandit_softmax_inverts_the_boltzmann_distribution():
    # Q = (0.2, 0.5), tau = 0.1: preferences exp(-3) = 0.0498 and 1, cumulative
    # (0.0498, 1.0498); u1 * 1.0498 < 0.0498 (u1 < 0.0474) picks arm 0
    agent = agent_with(
        QBanditConfig(selection="softmax", tau=0.1), [1.0] * 2, [1.0] * 2, 3, Q=[0.2, 0.5]
    )
    u = np.array([[0.0, 0.04], [0.0, 0.05], [0.0, 0.99]])
    assert agent.select(4, u).tolist() == [0, 1, 1]
    many = agent_with(
        QBanditConfig(selection="softmax", tau=0.1), [1.0] * 2, [1.0] * 2, RUNS, Q=[0.2, 0.5]
    )
    p0 = math.exp(-3) / (1 + math.exp(-3))
    assert np.mean(many.select(4, uniforms(RUNS, 2)) == 0) == pytest.approx(p0, abs=0.015)


def test_q_bandit_update_is_a_constant_step_toward_the_reward():
    agent = make_agent(QBanditConfig(alpha=0.1), 2, 2)
    agent.update(np.array([0, 1]), np.array([True, False]))
    agent.update(np.array([0, 1]), np.array([True, False]))
    # 0 -> 0.1 -> 0.1 + 0.1 (1 - 0.1) = 0.19; a loss from 0 stays 0
    np.testing.assert_allclose(agent.Q, [[0.19, 0.0], [0.0, 0.0]])


def test_counting_update_adds_a_success_or_a_failure_to_the_pulled_arm():
    agent = make_agent(LSConfig(), 2, 3)
    agent.update(np.array([2, 0]), np.array([True, False]))
    np.testing.assert_array_equal(agent.S, [[0, 0, 1], [0, 0, 0]])
    np.testing.assert_array_equal(agent.F, [[0, 0, 0], [1, 0, 0]])


def test_thompson_inverts_each_arms_beta_posterior():
    # arm 0: Beta(1, 10), inverse CDF 1 - (1 - u)^(1/10); arm 1: Beta(10, 1), u^(1/10)
    # u = (0.5, 0.5): theta = (0.067, 0.933) -> arm 1
    # u = (0.99999, 0.00001): theta = (1 - 1e-5^0.1, 1e-5^0.1) = (0.684, 0.316) -> arm 0
    agent = agent_with(ThompsonConfig(), [0.0, 9.0], [9.0, 0.0], 2)
    u = np.array([[0.5, 0.5, 0.0], [0.99999, 0.00001, 0.0]])
    assert agent.select(18, u).tolist() == [1, 0]


def thompson_inverting_every_arm(agent, t, u):
    """The reference for Thompson's screened ``select``: invert every arm's Beta CDF."""
    K = agent.S.shape[1]
    if t < K:
        return try_untried(agent.n, u[:, K])
    a, b = agent.posterior()
    return argmax_random_tie(betaincinv(a, b, u[:, :K]), u[:, K])


@pytest.mark.parametrize(
    ("cfg", "probs"),
    [
        (ThompsonConfig(), [0.6, 0.4]),
        (ThompsonConfig(), [0.9] + [0.8] * 9),
        (ThompsonConfig(prior_alpha=2.0, prior_beta=0.5), [0.5, 0.5, 0.45]),
    ],
    ids=["k2", "k10", "k3-prior"],
)
def test_thompson_screening_makes_the_choices_of_inverting_every_arm(cfg, probs):
    # Step by step over a learning run, with posteriors from wide to narrow and close arms.
    runs, K = 300, len(probs)
    agent = make_agent(cfg, runs, K)
    rng = np.random.default_rng(3)
    for t in range(1500):
        u = rng.random((runs, K + 1))
        arm = agent.select(t, u)
        np.testing.assert_array_equal(arm, thompson_inverting_every_arm(agent, t, u))
        agent.update(arm, rng.random(runs) < np.asarray(probs)[arm])


def test_unknown_agent_name_is_a_clear_error():
    class Unknown:
        name = "greedy"

    with pytest.raises(ValueError, match="unknown bandit agent 'greedy'"):
        make_agent(Unknown(), 1, 2)


@pytest.mark.parametrize(
    ("build", "key"),
    [
        (lambda: EpsilonGreedyConfig(epsilon=1.5), r"agent\.epsilon=1\.5"),
        (lambda: QBanditConfig(alpha=0.0), r"agent\.alpha=0\.0"),
        (lambda: QBanditConfig(tau=0.0), r"agent\.tau=0\.0"),
        (lambda: EpsilonGreedyConfig(d=0.0), r"agent\.d=0\.0"),
        (lambda: LSConfig(reference="mean"), r"agent\.reference='mean'"),
        (lambda: LSConfig(aspiration="median"), r"agent\.aspiration='median'"),
        (lambda: BanditTaskConfig(probs=[0.5, 1.2]), r"task\.probs\[1\]=1\.2"),
        (lambda: BanditTaskConfig(probs=[0.5]), r"task\.probs=\[0\.5\]"),
        (lambda: BanditTaskConfig(prior="uniform", arms=1), r"task\.arms=1"),
        (lambda: BanditTaskConfig(horizon=0), r"task\.horizon=0"),
        (lambda: BanditTaskConfig(horizon=10, checkpoints=11), r"task\.checkpoints=11"),
    ],
)
def test_out_of_range_configs_raise_config_error_naming_the_key(build, key):
    with pytest.raises(ConfigError, match=key):
        build()
