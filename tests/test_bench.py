"""The benchmarks run and report every ratio they promise (their values are not tested)."""

from __future__ import annotations

import json
import subprocess
import sys


def run_bench(tmp_path, *args: str) -> dict:
    out = tmp_path / "bench.json"
    subprocess.run(
        [sys.executable, "-m", "lsq.bench", *args, "--json", str(out)],
        check=True,
        capture_output=True,
    )
    return json.loads(out.read_text())


def test_bandit_benchmark_reports_its_ratio(tmp_path):
    result = run_bench(
        tmp_path,
        "bandit",
        "--runs",
        "20",
        "--loop-runs",
        "1",
        "--horizon",
        "300",
        "--repeats",
        "1",
        "--memory-runs",
        "20",
        "--memory-horizon",
        "100",
    )
    assert {"vectorized_us_per_run_step", "loop_us_per_run_step", "speedup"} <= set(result)
    assert (
        result["speedup"] == result["loop_us_per_run_step"] / result["vectorized_us_per_run_step"]
    )
    assert result["peak_rss_mb"] > 0


def test_swing_benchmark_reports_its_ratios(tmp_path):
    result = run_bench(
        tmp_path, "swing", "--trials", "4", "--steps", "20", "--threads", "1", "--naive-trials", "1"
    )
    keys = {
        "physics_us_per_trial_step",
        "engine_us_per_trial_step",
        "naive_us_per_trial_step",
        "engine_over_physics",
        "naive_over_engine",
    }
    assert keys <= set(result)
    assert result["engine_over_physics"] == (
        result["engine_us_per_trial_step"] / result["physics_us_per_trial_step"]
    )


def test_acrobot_benchmark_reports_its_ratios_side_by_side(tmp_path):
    result = run_bench(
        tmp_path,
        "acrobot",
        "--trials",
        "4",
        "--steps",
        "20",
        "--naive-trials",
        "1",
        "--repeats",
        "2",
    )
    for ratio, (top, bottom) in {
        "engine_over_physics": ("engine", "physics"),
        "naive_over_engine": ("naive", "engine"),
    }.items():
        assert result[ratio] == (
            result[f"{top}_us_per_trial_step"] / result[f"{bottom}_us_per_trial_step"]
        )
    assert (result["chunk_size"], result["control_steps"], result["repeats"]) == (4, 20, 2)


def test_cartpole_benchmark_reports_its_ratios_side_by_side(tmp_path):
    result = run_bench(
        tmp_path,
        "cartpole",
        *("--trials", "3", "--steps", "20", "--naive-trials", "1", "--repeats", "2"),
    )
    assert result["engine_over_physics"] == (
        result["engine_us_per_trial_step"] / result["physics_us_per_trial_step"]
    )
    assert result["engine_over_rollout_physics"] == (
        result["engine_us_per_trial_step"] / result["rollout_physics_us_per_trial_step"]
    )
    assert (result["chunk_size"], result["control_steps"], result["repeats"]) == (3, 20, 2)


def test_acrobot_v1_benchmark_reports_its_ratio_side_by_side(tmp_path):
    result = run_bench(
        tmp_path,
        "acrobot_v1",
        "--trials",
        "4",
        "--steps",
        "20",
        "--gym-trials",
        "1",
        "--repeats",
        "2",
    )
    assert result["gymnasium_over_engine"] == (
        result["gymnasium_us_per_trial_step"] / result["engine_us_per_trial_step"]
    )
    assert (result["chunk_size"], result["control_steps"], result["repeats"]) == (4, 20, 2)
    assert result["gymnasium_version"] == "1.4.0"


def test_dm_suite_benchmark_reports_its_ratio_side_by_side(tmp_path):
    result = run_bench(tmp_path, "dm_suite", "--trials", "2", "--steps", "20", "--repeats", "2")
    for ratio, bottom in {
        "engine_over_suite": "suite",
        "engine_over_suite_in_turn": "suite_in_turn",
    }.items():
        assert result[ratio] == (
            result["engine_us_per_trial_step"] / result[f"{bottom}_us_per_trial_step"]
        )
    assert (result["chunk_size"], result["control_steps"], result["repeats"]) == (2, 20, 2)
    assert result["task"] == "pendulum swingup"


def test_stacking_benchmark_reports_its_ratio_side_by_side(tmp_path):
    result = run_bench(
        tmp_path,
        "stacking",
        *("--task", "cartpole", "--trials", "2", "--episodes", "1", "--episode-steps", "20"),
    )
    assert result["separate_over_stacked"] == (
        result["separate_us_per_trial_step"] / result["stacked_us_per_trial_step"]
    )
    # the same stack with an agent per LS-Q reading, beside
    assert result["by_reading_over_stacked"] == (
        result["by_reading_us_per_trial_step"] / result["stacked_us_per_trial_step"]
    )
    assert (result["conditions"], result["useful_trial_steps"], result["repeats"]) == (11, 880, 2)


def test_gymnasium_benchmark_reports_its_ratios_side_by_side(tmp_path):
    result = run_bench(tmp_path, "gymnasium", *("--trials", "3", "--steps", "30", "--repeats", "2"))
    assert result["engine_over_vector_env"] == (
        result["engine_us_per_trial_step"] / result["vector_env_us_per_trial_step"]
    )
    # the engine's own vector env doing only what the engine asks of it, beside
    assert result["engine_over_masked_resets"] == (
        result["engine_us_per_trial_step"] / result["masked_resets_us_per_trial_step"]
    )
    assert result["masked_resets_over_vector_env"] == (
        result["masked_resets_us_per_trial_step"] / result["vector_env_us_per_trial_step"]
    )
    # CartPole-v1's engine drives SyncVectorEnv: its native vector env is reported beside
    assert result["vectorization_mode"] == "sync"
    assert result["engine_over_native"] == (
        result["engine_us_per_trial_step"] / result["native_us_per_trial_step"]
    )
    assert (result["chunk_size"], result["control_steps"], result["repeats"]) == (3, 30, 2)
    assert result["engine_resets_per_trial_step"] > 0  # random actions end episodes
