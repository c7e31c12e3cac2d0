"""The sanity problems of lsq.studies.td_sanity: their known answers by hand, the budget rule,
controls that show the harness can pass and fail, and the recorded pass/fail table."""

from __future__ import annotations

import json
from dataclasses import asdict

import numpy as np
import pytest
import yaml

from lsq.studies import td_sanity as sanity
from lsq.td.config import LSQConfig, QEpsilonGreedyConfig, QSoftmaxConfig, UCBQConfig

# ---- known answers ----------------------------------------------------------------------


def test_bandit_optimum_and_budget_by_hand():
    task = sanity.bandit_low()
    # Every pull ends in the terminal state: Q* = the arm's win probability at any gamma.
    for gamma in (0.8, 0.9, 0.95):
        np.testing.assert_allclose(task.optimal_q(gamma), [[0.25, 0.05]], atol=1e-12)
    # Uniform policy: each arm half the pulls -> 100 visits after 200 steps.
    assert task.budget == 200


def test_chain_optimum_by_hand():
    task = sanity.chain()
    Q = task.optimal_q(0.9)
    # Forward forever from the end: 1 / (1 - 0.9) = 10; forward from s: 0.9^(4-s) * 10.
    # Back: 0.2 + 0.9 V*(0) = 0.2 + 0.9 * 6.561 = 6.1049 everywhere.
    np.testing.assert_allclose(Q[:, 0], [6.561, 7.29, 8.1, 9.0, 10.0], atol=1e-9)
    np.testing.assert_allclose(Q[:, 1], 6.1049, atol=1e-9)
    # The smallest gap is at the start: 6.561 - 6.1049 = 0.4561 (forward wins at 0.8, 0.95 too).
    for gamma in (0.8, 0.95):
        assert (np.argmax(task.optimal_q(gamma), axis=1) == 0).all()


def test_chain_budget_by_hand():
    # Uniform policy: state k+1 is entered from k by forward (1/2), so the stationary
    # distribution is 1/2, 1/4, 1/8, 1/16 and, the last state keeping itself on forward,
    # 1/16.  The rarest optimal (state, action), (3, forward) or (4, forward), has rate
    # 1/32: 100 visits take 3200 steps.
    task = sanity.chain()
    np.testing.assert_allclose(task.uniform_visit_rates(), [1 / 2, 1 / 4, 1 / 8, 1 / 16, 1 / 16])
    assert task.budget == 3200


def test_chain_policy_values_by_hand():
    task = sanity.chain()
    policies = np.array([[1, 1, 1, 1, 1], [0, 0, 0, 0, 0], [1, 0, 0, 0, 0]])
    values = task.policy_values(policies, np.full(3, 0.9))
    # always back: 0.2 / (1 - 0.9) = 2; always forward: 6.561; back at the start only:
    # V(0) = 0.2 + 0.9 V(0) -> 2 (the start never moves on).
    np.testing.assert_allclose(values[:, 0], [2.0, 6.561, 2.0], atol=1e-9)


def test_gridworld_model():
    task = sanity.gridworld()
    assert (task.n_states, task.n_actions, task.terminal) == (8, 4, 8)
    np.testing.assert_allclose(task.prob.sum(axis=2), 1.0)
    # From the cell below the goal, (1, 2), "up" reaches it with 0.8 (reward 1), slips
    # left with 0.1 to (1, 1) and right with 0.1 into the wall (stays at (1, 2)).
    cell = 1 * 3 + 2
    outcomes = sorted(
        zip(task.prob[cell, 0], task.next_state[cell, 0], task.reward[cell, 0], strict=True)
    )
    assert [(round(p, 3), int(s), r) for p, s, r in outcomes] == [
        (0.1, 4, 0.0),
        (0.1, 5, 0.0),
        (0.8, 8, 1.0),
    ]
    # Optimal first moves from the start: up or right (by symmetry equal), never down/left.
    Q = task.optimal_q(0.9)
    assert abs(Q[0, 0] - Q[0, 3]) < 1e-12 and Q[0, 0] > Q[0, 1] + 0.05
    rates = task.uniform_visit_rates()
    P, _ = task.transitions()
    M = P.mean(axis=1)
    M[:, 0] += 1 - M.sum(axis=1)
    np.testing.assert_allclose(rates @ M, rates, atol=1e-12)  # stationary
    # The rarest states, (1, 2) and (2, 1), have rate 2/27: 100 / (2/27 / 4) = 5400 steps.
    np.testing.assert_allclose(rates.min(), 2 / 27)
    assert task.budget == 5400


@pytest.mark.parametrize("name", sorted(sanity.TASKS))
def test_optimal_policy_visits_every_state_at_the_experiments_discounts(name):
    task = sanity.TASKS[name]()
    for gamma in (0.8, 0.9, 0.95):
        assert task.optimal_support(gamma).all()


def test_threshold_is_one_percent_of_the_way_from_uniform_to_optimal():
    task = sanity.bandit_low()
    # V* = 0.25, uniform 0.15: 0.25 - 0.01 * 0.10 = 0.249.
    assert sanity.threshold(task, 0.9) == pytest.approx(0.249)


# ---- controls: the harness can pass and can fail --------------------------------------


@pytest.mark.parametrize("name", sorted(sanity.TASKS))
def test_a_uniform_explorer_passes_every_task(name):
    """Q-learning acting uniformly at random (epsilon 1; its greedy policy is argmax Q)
    sees every optimal action about VISITS times within the budget: it must pass."""
    row = sanity.run(sanity.TASKS[name](), QEpsilonGreedyConfig(epsilon=1.0))
    assert row["passed"], row


@pytest.mark.parametrize("name", ["chain", "gridworld"])
def test_a_greedy_learner_fails_where_exploration_is_needed(name):
    """epsilon 0 from Q = 0: in the chain "back" pays at once and forward never again;
    it must fail."""
    row = sanity.run(sanity.TASKS[name](), QEpsilonGreedyConfig(epsilon=0.0))
    assert not row["passed"], row


def test_a_tiny_budget_fails():
    row = sanity.run(sanity.gridworld(), QEpsilonGreedyConfig(epsilon=1.0), budget=20)
    assert not row["passed"] and row["budget"] == 20


# ---- the recorded table ----------------------------------------------------------------

# The configurations the giant-swing experiments ran when this table was recorded (their
# defaults), and the reconstructions of docs/ls_q.md.  Pass (True) / fail per task, as
# `python -m lsq.studies.td_sanity --json F` reported it (bandit_low, chain, gridworld).
CONFIGS = {
    "q_egreedy": QEpsilonGreedyConfig(),
    "q_softmax": QSoftmaxConfig(),
    "ls_q": LSQConfig(),
    "ucb_q": UCBQConfig(),
    **sanity.VARIANTS,
    # swing_tuning's candidates (issue 11, part 3), those not equal to one above
    **{f"q_egreedy eps{e} alpha{a}": QEpsilonGreedyConfig(epsilon=e, alpha=a)
       for e, a in [(0.05, 0.1), (0.05, 0.3), (0.1, 0.3), (0.2, 0.1), (0.2, 0.3)]},
    **{f"q_softmax tau{t} alpha{a}": QSoftmaxConfig(tau=t, alpha=a)
       for t, a in [(0.03, 0.1), (0.03, 0.3), (0.1, 0.3), (0.3, 0.1), (0.3, 0.3)]},
    "ls_q alpha0.3": LSQConfig(alpha=0.3),
    "ls_q/aspiration alpha0.3": LSQConfig(normalize="aspiration", alpha=0.3),
    "ls_q/td_sign alpha0.3": LSQConfig(table="td_sign", alpha=0.3),
    "ucb_q alpha0.3": UCBQConfig(alpha=0.3),
    "ucb_q/per_state alpha0.3": UCBQConfig(normalize="per_state", alpha=0.3),
    "ucb_q/aspiration alpha0.3": UCBQConfig(normalize="aspiration", alpha=0.3),
    "ucb_q alpha0.05": UCBQConfig(alpha=0.05),
    "ucb_q/per_state alpha0.05": UCBQConfig(normalize="per_state", alpha=0.05),
}  # fmt: skip
EXPECTED = {
    "q_egreedy": (True, False, False),
    "q_softmax": (True, False, True),
    "ls_q": (False, False, False),
    "ucb_q": (False, False, False),
    "ls_q/per_state": (False, False, False),
    "ls_q/discounted": (True, False, False),
    "ls_q/per_state+discounted": (False, False, False),
    "ls_q/aspiration": (False, False, False),
    "ls_q/aspiration_running": (False, False, False),
    "ls_q/td_sign": (False, False, False),
    "ls_q/advantage_sign": (False, False, False),
    "ls_q/softmax": (False, True, False),
    "ls_q/aspiration+softmax": (True, False, True),
    "ucb_q/per_state": (False, False, False),
    "ucb_q/aspiration": (False, False, False),
    "q_egreedy eps0.05 alpha0.1": (True, False, False),
    "q_egreedy eps0.05 alpha0.3": (True, False, False),
    "q_egreedy eps0.1 alpha0.3": (True, False, False),
    "q_egreedy eps0.2 alpha0.1": (True, False, False),
    "q_egreedy eps0.2 alpha0.3": (True, False, False),
    "q_softmax tau0.03 alpha0.1": (True, False, False),
    "q_softmax tau0.03 alpha0.3": (True, False, False),
    "q_softmax tau0.1 alpha0.3": (True, False, False),
    "q_softmax tau0.3 alpha0.1": (True, False, True),
    "q_softmax tau0.3 alpha0.3": (True, False, True),
    "ls_q alpha0.3": (False, False, False),
    "ls_q/aspiration alpha0.3": (False, False, False),
    "ls_q/td_sign alpha0.3": (False, False, False),
    "ucb_q alpha0.3": (False, False, False),
    "ucb_q/per_state alpha0.3": (False, False, False),
    "ucb_q/aspiration alpha0.3": (False, False, False),
    "ucb_q alpha0.05": (False, False, False),
    "ucb_q/per_state alpha0.05": (False, False, False),
}


@pytest.fixture(scope="module")
def recorded():
    return sanity.table(CONFIGS)


def test_the_pass_fail_table_is_the_recorded_one(recorded):
    tasks = list(sanity.TASKS)
    got = {}
    for row in recorded:
        got.setdefault(row["config"], [None] * len(tasks))[tasks.index(row["task"])] = row["passed"]
    assert {k: tuple(v) for k, v in got.items()} == EXPECTED
    for row in recorded:  # "passed" is the rule applied to the fraction
        assert row["passed"] == (row["optimal_fraction"] >= sanity.PASS_FRACTION)
        assert (
            row["trials"] == sanity.TRIALS and row["budget"] == sanity.TASKS[row["task"]]().budget
        )


@pytest.mark.parametrize("name", ["chain", "bandit_low"])
def test_stacked_configurations_get_the_rows_they_get_alone(name):
    """run_stacked (what table() does for configurations that differ only in numbers)
    equals run() of each configuration alone, row for row."""
    task = sanity.TASKS[name]()
    cfgs = [QEpsilonGreedyConfig(epsilon=1.0), QEpsilonGreedyConfig(epsilon=0.2, alpha=0.3,
            gamma=0.8), QEpsilonGreedyConfig(epsilon=0.0)]  # fmt: skip
    stacked = sanity.run_stacked(task, cfgs, trials=20)
    assert stacked == [sanity.run(task, cfg, trials=20) for cfg in cfgs]
    assert len({r["optimal_fraction"] for r in stacked}) > 1  # they differ


def test_every_experiment_configuration_is_in_the_recorded_table():
    """A giant-swing condition added to config/config.yaml must have its sanity result
    recorded here (run `python -m lsq.studies.td_sanity --json F`, then add it to EXPECTED)."""
    known = {repr(asdict(cfg)) for cfg in CONFIGS.values()}
    missing = [
        name for name, cfg in sanity.experiment_configs().items() if repr(asdict(cfg)) not in known
    ]
    assert not missing, f"no recorded sanity result for {missing}"


def test_command_writes_the_table(tmp_path, monkeypatch):
    config = {
        "experiments": {
            "probe": {
                "analysis": "swing",
                "trial": ["task=giant_swing"],
                "conditions": {"q_softmax": ["agent=q_softmax"]},
            }
        }
    }
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(config))
    monkeypatch.setattr(sanity, "VARIANTS", {})
    out = tmp_path / "sanity.json"
    sanity.main(["--json", str(out), "--config", str(path)])
    document = json.loads(out.read_text())
    rows = document["table"]
    assert [r["config"] for r in rows] == ["probe/q_softmax"] * 3
    expected = [sanity.run(make(), QSoftmaxConfig()) for make in sanity.TASKS.values()]
    assert [{k: v for k, v in r.items() if k != "config"} for r in rows] == expected
    assert document["tasks"]["chain"]["budget"] == 3200
    assert document["passes_all"] == []  # q_softmax fails the chain (EXPECTED above)
