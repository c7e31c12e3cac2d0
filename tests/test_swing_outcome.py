"""The sustained giant swing as an outcome: the table's flag, its summaries and curves."""

import numpy as np
import pandas as pd

from lsq.analysis import stats
from lsq.metrics import EpisodeAccumulator, giant_window_steps
from lsq.seeding import trial_seeds
from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.controller import PumpingController
from lsq.swing.engine import LockstepEngine
from lsq.td.config import QEpsilonGreedyConfig
from lsq.td.learn import run_chunk


def _table(flags: dict[int, list[bool]], condition="q", rotations=1) -> pd.DataFrame:
    rows = []
    for trial, per_episode in flags.items():
        for episode, flag in enumerate(per_episode):
            rows.append(
                dict(
                    problem="default", condition=condition, trial=trial, episode=episode,
                    random=episode == 0, reward=float(flag), rotations=rotations,
                    stagnant=False, q_change=0.1, giant_swing=flag,
                )
            )  # fmt: skip
    return pd.DataFrame(rows)


def test_first_giant_swing_episode_is_censored_and_at_end_needs_half_the_last_episodes():
    # 20 episodes: the last 10% is episodes 18 and 19.
    never = [False] * 20
    late = [False] * 12 + [True] * 8
    one_at_end = [False] * 19 + [True]
    early_then_lost = [False] * 3 + [True] * 10 + [False] * 7
    rows = _table({0: never, 1: late, 2: one_at_end, 3: early_then_lost})
    first = stats.first_giant_swing_episode(rows)
    assert first.tolist() == [20.0, 12.0, 19.0, 3.0]
    at_end = stats.giant_swing_at_end(stats.FINAL_FRACTION)(rows)
    assert at_end.tolist() == [0.0, 1.0, 1.0, 0.0]
    # rotations in every episode do not make it a giant swing
    assert stats.first_swing_episode(rows).tolist() == [0.0] * 4


def test_analyse_reports_the_giant_swing_summaries_curve_and_tests():
    rng = np.random.default_rng(0)
    flags_a = {t: list(rng.random(20) < 0.8) for t in range(12)}
    flags_b = {t: [False] * 20 for t in range(12)}
    table = pd.concat([_table(flags_a, "ls_q"), _table(flags_b, "q")], ignore_index=True)
    out = stats.analyse(table, "swing", "ls_q")
    final = out["final"].set_index(["condition", "metric"])
    assert final.loc[("q", "giant_swing_at_end"), "mean"] == 0.0
    assert final.loc[("q", "first_giant_swing_episode"), "median"] == 20.0
    expected = np.mean([np.mean(f[18:]) >= 0.5 for f in flags_a.values()])
    assert final.loc[("ls_q", "giant_swing_at_end"), "mean"] == expected
    curve = out["curves"].query("metric == 'giant_swing' and condition == 'ls_q'")
    np.testing.assert_allclose(curve["mean"], np.mean(list(flags_a.values()), axis=0))
    tested = out["tests"].set_index("metric")
    assert tested.loc["first_giant_swing_episode", "outcome"] == "target better"
    assert tested.loc["giant_swing_at_end", "outcome"] == "target better"


def test_a_table_without_the_flag_has_no_giant_swing_rows():
    table = _table({0: [True] * 5, 1: [False] * 5}).drop(columns="giant_swing")
    out = stats.analyse(table, "swing", "")
    assert "giant_swing_at_end" not in set(out["final"]["metric"])
    assert "giant_swing" not in set(out["curves"]["metric"])


def test_learning_table_has_the_flag_and_its_greedy_column():
    task = GiantSwingTaskConfig(episode_steps=60, episodes=2, greedy_evaluations=1)
    table = run_chunk(task, QEpsilonGreedyConfig(), trial_seeds(0, 0, 2), [0, 1])
    assert table["giant_swing"].dtype == bool
    assert not table["giant_swing"].any()  # 6 s from hanging still: no giant swing yet
    assert table["greedy_giant_swing"].isna().tolist() == [True, False, True, False]


def test_the_reference_controller_makes_giant_swing_episodes_and_random_actions_do_not():
    cfg = GiantSwingTaskConfig()
    steps = cfg.episode_steps
    controller = PumpingController(cfg)
    rng = np.random.default_rng(0)
    with LockstepEngine(cfg, 2) as engine:
        acc = EpisodeAccumulator(2, engine.n_actions, giant_window=giant_window_steps(0.1))
        s = engine.reset()
        angle, velocity = np.zeros(2), np.zeros(2)
        for _ in range(steps):
            a = controller.act(angle, velocity)
            a[1] = rng.integers(engine.n_actions)  # trial 1 acts at random
            out = engine.step(a)
            acc.update(s, a, out.rewards, out.bar_angle)
            s, angle, velocity = out.states.copy(), out.bar_angle.copy(), out.bar_velocity.copy()
    result = acc.result()
    assert result.giant_swing.tolist() == [True, False]
    assert result.rotations[0] > 50


def test_giant_swing_figure_draws_both_panels(tmp_path):
    from lsq.report import figures

    rng = np.random.default_rng(1)
    table = pd.concat(
        [
            _table({t: list(rng.random(10) < p) for t in range(6)}, condition)
            for condition, p in (("ls_q", 0.7), ("q", 0.1))
        ],
        ignore_index=True,
    )
    out = stats.analyse(table, "swing", "ls_q")
    fig = figures.giant_swing_figure(out)
    left, right = fig.axes
    assert len(left.get_lines()) == 2 and len(right.get_lines()) == 2
    paths = figures.save(fig, tmp_path, "giant_swing")
    assert all(p.stat().st_size > 1000 for p in paths)
