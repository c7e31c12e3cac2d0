"""Small versions of the calibration criteria (full numbers:
python -m lsq.studies.swing_calibration)."""

from lsq.studies.swing_calibration import (
    check_stability,
    controller_check,
    learnability,
    quick_q_learning_check,
    random_rotation_fraction,
)
from lsq.swing.config import GiantSwingTaskConfig

CFG = GiantSwingTaskConfig()


def test_random_actions_are_stable_with_bounded_energy():
    result = check_stability(CFG, trials=4, steps=600, threads=2)
    assert result["diverged"] is None
    assert result["max_energy_over_upright"] < 10


def test_random_actions_rarely_rotate():
    short = GiantSwingTaskConfig(episode_steps=300)
    assert random_rotation_fraction(short, trials=10)["no_rotation_fraction"] >= 0.9


def test_reference_controller_swings_within_30_seconds():
    result = controller_check(CFG, seconds=30.0)
    assert result["first_rotation_s"] is not None and result["first_rotation_s"] <= 30
    assert result["sustained"]


def test_quick_q_learning_check_runs():
    short = GiantSwingTaskConfig(episode_steps=50)
    result = quick_q_learning_check(short, trials=3, episodes=2)
    assert len(result["rotated_fraction_by_episode"]) == 2
    assert 0.0 <= result["rotated_fraction"] <= 1.0


def test_calibration_command_calibrates_the_task_of_the_given_overrides(tmp_path):
    import json
    import subprocess
    import sys

    out = tmp_path / "calibration.json"
    overrides = ["task=giant_swing", "agent=q_egreedy", "task.bar_damping=0.004"]
    result = subprocess.run(
        [sys.executable, "-m", "lsq.studies.swing_calibration", "--quick", "--skip-q",
         "--threads", "1", "--overrides", json.dumps(overrides), "--json", str(out)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "bar_damping=0.004" in result.stdout  # the printed config is the overridden one
    numbers = json.loads(out.read_text())
    assert set(numbers) == {"stability", "random_actions", "controller", "criteria"}
    assert numbers["stability"]["trials"] == 4
    learnable = numbers["criteria"]["learnable"]
    assert {"giant_swing_at_end", "median_first_giant_swing_episode", "passed"} <= set(learnable)
    assert learnable["trials"] == 3 and learnable["passed"] is False  # fewer than 20 trials
    from lsq.studies.swing_calibration import LEARNING_FIRST_TRIAL

    assert learnable["first_trial"] == LEARNING_FIRST_TRIAL == 50  # not the search's trials
    low, high = learnable["giant_swing_at_end_ci"]  # Wilson: contains the estimate
    assert 0 <= low <= learnable["giant_swing_at_end"] <= high <= 1
    assert numbers["criteria"]["not_trivial"]["passed"] == (
        numbers["random_actions"]["no_rotation_fraction"] >= 0.9
    )


def test_criterion_5_judges_the_giant_swing_at_the_end_and_its_first_episode(monkeypatch):
    import pandas as pd

    from lsq.td import learn

    def table(at_end: list[bool], first: int):
        def fake(task, agent, seeds, trial_ids, threads=1):
            rows = []
            for t, ends in zip(trial_ids, at_end, strict=True):
                for e in range(task.episodes):
                    swing = ends and e >= first
                    rows.append(dict(trial=t, episode=e, giant_swing=swing,
                                     rotations=int(swing), reward=1.0))  # fmt: skip
            return pd.DataFrame(rows)

        return fake

    cfg = GiantSwingTaskConfig()
    monkeypatch.setattr(learn, "run_chunk", table([True] * 14 + [False] * 6, first=10))
    result = learnability(cfg, trials=20)
    assert result["episodes"] == 100 and result["giant_swing_at_end"] == 0.7
    assert result["median_first_giant_swing_episode"] == 10 and result["passed"]
    monkeypatch.setattr(learn, "run_chunk", table([True] * 11 + [False] * 9, first=10))
    assert not learnability(cfg, trials=20)["passed"]  # 0.55 < 0.6
    monkeypatch.setattr(learn, "run_chunk", table([True] * 20, first=3))
    result = learnability(cfg, trials=20)
    assert result["giant_swing_at_end"] == 1.0 and not result["passed"]  # first at 3 < 5


def test_criterion_5_from_a_later_first_trial_runs_those_trials_of_the_seed(monkeypatch):
    """``first_trial`` k runs trials k.. of the seed: the same per-trial results as the
    same trials of a run from trial 0 (the command checks the default on trials 50..,
    which the calibration search did not run)."""
    from dataclasses import replace

    cfg = replace(GiantSwingTaskConfig(), episode_steps=100)
    whole = learnability(cfg, trials=3, episodes=3, episode_steps=100)
    later = learnability(cfg, trials=2, episodes=3, episode_steps=100, first_trial=1)
    assert later["first_trial"] == 1 and whole["first_trial"] == 0
    assert later["final_reward_per_trial"] == whole["final_reward_per_trial"][1:]
    assert whole["final_reward_per_trial"][0] != whole["final_reward_per_trial"][1]


def _summaries(at_end: list[float], first: list[float], condition="q_egreedy_tuned"):
    """Per-trial summaries as lsq.analysis.stats writes trials.csv, of one condition, with another
    condition's trials (all in a giant swing at the end) beside them."""
    import pandas as pd

    rows = [
        dict(problem="default", condition=condition, trial=t, giant_swing_at_end=a,
             first_giant_swing_episode=f)
        for t, (a, f) in enumerate(zip(at_end, first, strict=True))
    ] + [
        dict(problem="default", condition="other", trial=t, giant_swing_at_end=1.0,
             first_giant_swing_episode=9.0)
        for t in range(len(at_end))
    ]  # fmt: skip
    return pd.DataFrame(rows)


def test_criterion_5_from_trials_is_the_fraction_of_the_conditions_trials_in_a_giant_swing():
    """k of n trials of the condition end in a giant swing: k/n, its Wilson interval, the
    median first giant-swing episode; the other condition's trials do not count."""
    from lsq.studies.common import wilson
    from lsq.studies.swing_calibration import learned_from_trials

    at_end = [1.0] * 13 + [0.0] * 7  # 13 of 20
    first = [8.0] * 9 + [12.0] * 4 + [100.0] * 7  # the 7 never swing: censored at 100
    trials = _summaries(at_end, first).sample(frac=1.0, random_state=0)  # any row order
    result = learned_from_trials(trials, "q_egreedy_tuned", episodes=100, seed=20130201,
                                 experiment="swing")  # fmt: skip
    assert result["giant_swing_at_end"] == 13 / 20 and result["trials"] == 20
    assert result["giant_swing_at_end_ci"] == wilson(13, 20)
    assert result["median_first_giant_swing_episode"] == 12.0  # the 10th and 11th: 12, 12
    assert result["giant_swing_at_end_per_trial"] == at_end  # in trial order
    assert result["passed"]  # 0.65 >= 0.6, median 12 >= 5, 20 trials
    assert (result["experiment"], result["condition"], result["seed"]) == (
        "swing", "q_egreedy_tuned", 20130201,
    )  # fmt: skip
    assert result["episodes"] == 100 and result["first_trial"] == 0


def test_criterion_5_from_trials_fails_below_each_threshold():
    from lsq.studies.swing_calibration import learned_from_trials

    def judge(at_end, first):
        trials = _summaries(at_end, first)
        return learned_from_trials(trials, "q_egreedy_tuned", episodes=100, seed=1,
                                   experiment="swing")  # fmt: skip

    assert not judge([1.0] * 11 + [0.0] * 9, [10.0] * 20)["passed"]  # 0.55 < 0.6
    assert not judge([1.0] * 20, [3.0] * 20)["passed"]  # median first 3 < 5: trivial
    few = judge([1.0] * 19, [10.0] * 19)
    assert few["giant_swing_at_end"] == 1.0 and not few["passed"]  # 19 < 20 trials
    assert judge([1.0] * 12 + [0.0] * 8, [5.0] * 20)["passed"]  # 0.6 and 5: at the bounds


def test_criterion_5_from_trials_refuses_a_search_seed_an_unknown_condition_and_gaps():
    import pytest

    from lsq.studies.swing_calibration import SEARCH_SEEDS, learned_from_trials

    trials = _summaries([1.0] * 20, [10.0] * 20)
    kwargs = dict(episodes=100, experiment="swing")
    for seed in SEARCH_SEEDS:
        with pytest.raises(ValueError, match=f"seed={seed}: the calibration search ran it"):
            learned_from_trials(trials, "q_egreedy_tuned", seed=seed, **kwargs)
    with pytest.raises(ValueError, match="condition='q_egredy_tuned' has no trials"):
        learned_from_trials(trials, "q_egredy_tuned", seed=1, **kwargs)
    gap = trials.copy()
    gap.loc[0, "giant_swing_at_end"] = float("nan")  # a table without the giant-swing flag
    with pytest.raises(ValueError, match="lack \\['giant_swing_at_end'\\]"):
        learned_from_trials(gap, "q_egreedy_tuned", seed=1, **kwargs)
    two = trials.copy()
    two.loc[0, "problem"] = "hard"
    with pytest.raises(ValueError, match="several problems"):
        learned_from_trials(two, "q_egreedy_tuned", seed=1, **kwargs)


def test_search_seeds_are_every_seed_the_calibration_search_ran(repo):
    """SEARCH_SEEDS holds swing_search's seeds and every spec's criterion-5 and tuning
    seeds (docs/data), and no experiment of config.yaml runs one of them."""
    import json

    import yaml

    from lsq.studies import swing_search
    from lsq.studies.swing_calibration import SEARCH_SEEDS

    ran = {swing_search.SEARCH_SEED, swing_search.SEARCH_TUNING_SEED}
    for path in sorted((repo / "docs" / "data").glob("giant_swing_search*.json")):
        spec = json.loads(path.read_text())
        ran |= set(spec.get("criterion_5_seeds", []))
        ran |= {spec["tuning"]["seed"]} if "tuning" in spec else set()
    assert set(SEARCH_SEEDS) == ran
    config = yaml.safe_load((repo / "config" / "config.yaml").read_text())
    seeds = {name: e["seed"] for name, e in config["experiments"].items()}
    assert not {n: s for n, s in seeds.items() if s in ran}


def test_calibration_command_reads_criterion_5_from_the_trials_given(tmp_path):
    """--trials: criterion 5 is the given trials' (3 of 4 trials: 0.75), nothing simulated
    for it; a search's seed or an unknown condition stops the command, naming it."""
    import json
    import subprocess
    import sys

    path = tmp_path / "trials.csv"
    _summaries([1.0, 0.0, 1.0, 1.0], [6.0, 4.0, 7.0, 9.0]).to_csv(path, index=False)
    out = tmp_path / "calibration.json"
    task = json.dumps(["task=giant_swing", "agent=q_egreedy", "task.episodes=4"])

    def run(*extra):
        return subprocess.run(
            [sys.executable, "-m", "lsq.studies.swing_calibration", "--quick", "--skip-q",
             "--threads", "1", "--overrides", task,
             "--trials", str(path), "--experiment=swing", *extra, "--json", str(out)],
            capture_output=True, text=True, check=False,
        )  # fmt: skip

    result = run("--condition=q_egreedy_tuned", "--seed=20130201")
    assert result.returncode == 0, result.stderr
    learnable = json.loads(out.read_text())["criteria"]["learnable"]
    assert learnable["giant_swing_at_end"] == 0.75 and learnable["trials"] == 4
    assert learnable["median_first_giant_swing_episode"] == 6.5
    assert learnable["episodes"] == 4  # the task's, from --overrides
    assert learnable["passed"] is False  # 4 < 20 trials
    assert (learnable["experiment"], learnable["condition"], learnable["seed"]) == (
        "swing", "q_egreedy_tuned", 20130201,
    )  # fmt: skip
    refused = run("--condition=q_egreedy_tuned", "--seed=20121201")
    assert refused.returncode == 2 and "seed=20121201: the calibration search ran" in refused.stderr
    refused = run("--condition=ls_q", "--seed=20130201")
    assert refused.returncode == 2 and "condition='ls_q' has no trials" in refused.stderr
    refused = run("--condition=q_egreedy_tuned")
    assert refused.returncode == 2 and "--trials needs --seed" in refused.stderr
