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
