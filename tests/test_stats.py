"""Statistics: intervals, multiple-comparison correction, tests and their direction."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from lsq import io
from lsq.analysis import stats


def test_holm_matches_a_hand_computation():
    # sorted p = 0.01, 0.02, 0.04 with m = 3: 0.03, max(0.03, 0.04), max(0.04, 0.04)
    adjusted = stats.holm(np.array([0.04, 0.01, 0.02]))
    np.testing.assert_allclose(adjusted, [0.04, 0.03, 0.04])
    assert stats.holm(np.array([0.9, 0.8]))[0] == 1.0  # capped at 1


def test_bootstrap_interval_covers_the_mean_and_shrinks_with_n():
    rng = np.random.default_rng(0)
    small = rng.normal(5, 1, size=(20, 1))
    large = rng.normal(5, 1, size=(2000, 1))
    for values in (small, large):
        mean, low, high = stats.bootstrap_mean_ci(values)
        assert low[0] < mean[0] < high[0]
    width_small = np.subtract(*stats.bootstrap_mean_ci(small)[2:0:-1])
    width_large = np.subtract(*stats.bootstrap_mean_ci(large)[2:0:-1])
    assert width_large < width_small / 5  # ~ 1/sqrt(100) = 1/10


def test_bootstrap_interval_has_nominal_coverage():
    rng = np.random.default_rng(1)
    data = rng.normal(0, 1, size=(400, 30))  # 400 experiments of 30 samples, true mean 0
    covered = 0
    for row in data:
        _, low, high = stats.bootstrap_mean_ci(row, samples=500)
        covered += low[0] <= 0 <= high[0]
    assert 0.88 <= covered / len(data) <= 0.99


def bandit_table(shift: float, n: int = 40) -> pd.DataFrame:
    """Two conditions on one problem; the target's regret is lower by ``shift``."""
    rng = np.random.default_rng(2)
    rows = []
    for trial in range(n):
        base = rng.normal(20, 3)
        for condition, regret in (("ls", base - shift), ("ucb", base + rng.normal(0, 0.5))):
            for step, fraction in ((50, 0.5), (100, 1.0)):
                rows.append(
                    dict(
                        problem="p",
                        condition=condition,
                        trial=trial,
                        step=step,
                        regret=regret * fraction,
                        accuracy=0.8,
                    )
                )
    return pd.DataFrame(rows)


@pytest.mark.parametrize(
    ("shift", "outcome"),
    [(3.0, "target better"), (-3.0, "target worse"), (0.0, "no significant difference")],
)
def test_tests_report_the_direction_of_a_real_difference(shift, outcome):
    out = stats.analyse(bandit_table(shift), "bandit", "ls")["tests"]
    row = out.set_index("other").loc["ucb"]
    assert row["outcome"] == outcome
    assert row["ci_low"] <= row["diff_mean"] <= row["ci_high"]
    if shift:
        assert np.sign(row["diff_mean"]) == -np.sign(shift)


def test_unpaired_comparison_for_the_swing():
    rng = np.random.default_rng(3)
    rows = []
    for condition, level in (("ls_q", 0.6), ("q", 0.4)):
        for trial in range(30):
            for episode in range(10):
                rows.append(
                    dict(
                        problem="default",
                        condition=condition,
                        trial=trial,
                        episode=episode,
                        random=episode == 0,
                        reward=level * 1000 + rng.normal(0, 20),
                        rotations=int(episode > 3),
                        stagnant=False,
                        swinging=True,
                        q_change=0.1,
                    )
                )
    out = stats.analyse(pd.DataFrame(rows), "swing", "ls_q")
    final = out["tests"].set_index("metric").loc["final_reward"]
    assert final["test"] == "mannwhitneyu" and final["outcome"] == "target better"
    first = out["final"].query("metric == 'first_swing_episode'")
    assert (first["mean"] == 4).all()


def test_first_swing_is_censored_after_the_last_episode():
    rows = pd.DataFrame(dict(trial=[0, 0, 1, 1], episode=[0, 1, 0, 1], rotations=[0, 2, 0, 0]))
    assert stats.first_swing_episode(rows).tolist() == [1.0, 2.0]


def test_truncated_results_file_is_an_error_naming_it(tmp_path):
    path = tmp_path / "chunk-000.parquet"
    io.write_table(path, bandit_table(1.0))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(io.ResultsFileError, match="chunk-000.parquet"):
        io.read_table(path)


def test_missing_columns_are_an_error_naming_the_file(tmp_path):
    path = tmp_path / "t.parquet"
    io.write_table(path, pd.DataFrame({"trial": [0]}))
    with pytest.raises(io.ResultsFileError, match="lacks columns"):
        io.read_table(path, ["trial", "regret"])


def test_results_files_get_the_usual_permissions(tmp_path):
    import os

    path = tmp_path / "t.parquet"
    io.write_table(path, pd.DataFrame({"trial": [0]}))
    mask = os.umask(0)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask


def test_late_slope_is_the_least_squares_slope_over_the_last_episodes():
    from lsq.analysis.stats import late_slope

    episodes = np.arange(8)
    rows = pd.DataFrame(
        {
            "trial": np.repeat([0, 1, 2], 8),
            "episode": np.tile(episodes, 3),
            # rising 3 per episode late only; flat; falling 1 per episode throughout
            "reward": np.r_[
                np.where(episodes < 4, 0.0, 3.0 * episodes), np.full(8, 5.0), -episodes
            ],
        }
    )
    slope = late_slope("reward", 0.5)(rows)  # episodes 4..7
    np.testing.assert_allclose(slope.to_numpy(), [3.0, 0.0, -1.0])
    assert slope.index.tolist() == [0, 1, 2]
    assert late_slope("reward", 0.5)(rows[rows.episode == 0]).isna().all()  # one episode


def test_last_evaluated_takes_each_trials_last_greedy_evaluation():
    nan = np.nan
    rows = pd.DataFrame(
        {
            "trial": np.repeat([0, 1, 2], 4),
            "episode": np.tile(np.arange(4), 3),
            # trial 0: evaluated after episodes 1 and 3; trial 1: after 1 only; 2: never
            "greedy_stagnant": [nan, 1.0, nan, 0.0, nan, 1.0, nan, nan, nan, nan, nan, nan],
        }
    )
    summary = stats.last_evaluated("greedy_stagnant")
    np.testing.assert_array_equal(summary(rows).to_numpy(), [0.0, 1.0, nan])
    assert summary(rows.iloc[::-1]).tolist()[:2] == [0.0, 1.0]  # by episode, not row order
    assert summary(rows.drop(columns="greedy_stagnant")).isna().all()


def test_a_summary_no_trial_has_is_left_out_of_finals_and_tests():
    # A swing run without greedy evaluation: greedy_* summaries are NaN for every trial.
    rows = []
    for condition, level in (("ls_q", 0.6), ("q", 0.4)):
        for trial in range(5):
            for episode in range(4):
                rows.append(
                    dict(
                        problem="default", condition=condition, trial=trial, episode=episode,
                        random=episode == 0, reward=level * 1000 + trial, rotations=0,
                        stagnant=False, q_change=0.1, greedy_stagnant=np.nan,
                        greedy_reward=np.nan,
                    )
                )  # fmt: skip
    out = stats.analyse(pd.DataFrame(rows), "swing", "ls_q")
    assert "greedy_stagnant" not in set(out["final"]["metric"])
    assert "greedy_stagnant" not in set(out["tests"]["metric"])
    assert "final_reward" in set(out["tests"]["metric"])
    with_greedy = pd.DataFrame(rows).assign(greedy_stagnant=lambda t: (t.condition == "q") * 1.0)
    out = stats.analyse(with_greedy, "swing", "ls_q")
    greedy = out["final"].query("metric == 'greedy_stagnant'").set_index("condition")["mean"]
    assert greedy.to_dict() == {"ls_q": 0.0, "q": 1.0}


def test_a_tests_table_without_rows_keeps_its_header(tmp_path):
    # an experiment without a target (swing_tuning, swing_robustness) has no comparison
    table = tmp_path / "t.parquet"
    bandit_table(1.0, n=4).to_parquet(table)
    stats.main(["--analysis", "bandit", "--outdir", str(tmp_path / "out"), str(table)])
    written = pd.read_csv(tmp_path / "out" / "tests.csv")  # an empty file raises here
    assert list(written.columns) == list(stats.TESTS_COLUMNS) and written.empty
    with_target = stats.analyse(bandit_table(1.0, n=4), "bandit", "ls")["tests"]
    assert list(with_target.columns) == list(stats.TESTS_COLUMNS) and len(with_target) > 0


def test_an_empty_tests_file_of_an_older_run_reads_with_its_columns(tmp_path):
    for name in ("curves", "final", "trials"):
        pd.DataFrame({"problem": ["p"]}).to_csv(tmp_path / f"{name}.csv", index=False)
    (tmp_path / "tests.csv").write_text("\n")
    read = stats.read_stats(tmp_path)["tests"]
    assert list(read.columns) == list(stats.TESTS_COLUMNS) and read.empty
