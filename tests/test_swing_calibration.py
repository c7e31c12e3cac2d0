"""Small versions of the calibration criteria (full numbers: python -m lsq.swing.calibrate)."""

from lsq.swing.calibrate import (
    check_stability,
    controller_check,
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
        [sys.executable, "-m", "lsq.swing.calibrate", "--quick", "--skip-q", "--threads", "1",
         "--overrides", json.dumps(overrides), "--json", str(out)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "bar_damping=0.004" in result.stdout  # the printed config is the overridden one
    numbers = json.loads(out.read_text())
    assert set(numbers) == {"stability", "random_actions", "controller"}
    assert numbers["stability"]["trials"] == 4
