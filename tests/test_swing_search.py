"""The calibration search: its spec is validated, candidates are ranked, stages stop early."""

import json
import subprocess
import sys
from dataclasses import replace

import pytest

from lsq.swing import search
from lsq.validation import ConfigError


def test_grid_expands_and_single_candidates_pass_through():
    grid = {"servo_torque_limit": [0.4, 0.5], "bar_damping": [0.002, 0.004]}
    spec = {"candidates": [{"grid": grid}, {"joint_damping": 0.01}]}
    items = search.candidates(spec)
    assert len(items) == 5 and items[-1] == {"joint_damping": 0.01}
    assert {"servo_torque_limit": 0.5, "bar_damping": 0.002} in items


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ({"candidates": [{"grid": {"bar_mass": [1.0]}}]}, "unknown parameter 'bar_mass'"),
        ({"candidates": [{"integrator": "Euler"}]}, "unknown parameter 'integrator'"),
        ({"candidates": [{"state_angle": "hips"}]}, "state_angle='hips' is not one of"),
        ({"candidates": [{"include_posture": 1}]}, "include_posture=1 is not one of"),
        ({"candidates": [{"grid": {"servo_kp": []}}]}, "servo_kp has an empty range"),
        ({"candidates": [{"hip_targets_deg": []}]}, "hip_targets_deg has an empty list"),
        ({"candidates": [{"servo_torque_limit": 5.0}]}, "servo_torque_limit=5.0 is out of range"),
        ({"candidates": []}, "candidates is empty"),
        ({"candidates": [{"arm_mass": 0.2}], "seeds": [1]}, "unknown key"),
    ],
)
def test_bad_specs_are_refused_naming_the_key(spec, message):
    with pytest.raises(ConfigError, match=message):
        search.candidates(spec)


def test_command_refuses_an_unknown_knob_before_running_anything(tmp_path):
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps({"candidates": [{"grid": {"gravity": [9.81]}}]}))
    out = tmp_path / "search.csv"
    result = subprocess.run(
        [sys.executable, "-m", "lsq.swing.calibrate", "--search", str(spec),
         "--search-out", str(out)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode != 0 and "gravity" in result.stderr
    assert not out.exists()


def test_distance_is_zero_for_today_and_grows_with_the_change():
    today = search.TODAY  # the domain before the search (giant_swing_hard)
    assert (today.servo_torque_limit, today.integrator) == (0.4, "implicitfast")
    assert search.distance(today) == 0
    near = search.distance(replace(today, servo_torque_limit=0.5))
    far = search.distance(replace(today, servo_torque_limit=0.8))
    assert 0 < near < far
    two = search.distance(replace(today, servo_torque_limit=0.5, bar_damping=0.004))
    assert two > near
    assert search.distance(replace(today, hip_targets_deg=[-90.0, 0.0, 90.0])) == 0.5
    # the physics step is the base of a search, not a knob
    assert search.distance(replace(today, timestep=0.02, integrator="RK4")) == 0


def test_pick_prefers_passing_then_closest_else_the_best_screened_at_the_furthest_stage():
    rows = [
        {"changes": "a", "distance": 0.1, "stage": 2, "passed": False},
        {"changes": "b", "distance": 0.9, "stage": 3, "passed": True},
        {"changes": "c", "distance": 0.5, "stage": 3, "passed": True},
        {"changes": "d", "distance": 0.2, "stage": 3, "passed": False},
    ]
    assert search.pick(rows)["changes"] == "c"
    failing = [dict(r, passed=False) for r in rows]
    assert search.pick(failing)["changes"] == "d"  # the closest of those at stage 3
    screened = [
        {"changes": "today", "distance": 0.0, "stage": 2, "passed": False,
         "step_converged": "True", "screen_giant_swing": 0.0, "screen_rotating": 0.01},
        {"changes": "strong", "distance": 1.1, "stage": 2, "passed": False,
         "step_converged": "False", "screen_giant_swing": 0.0, "screen_rotating": 0.3},
        {"changes": "medium", "distance": 0.7, "stage": 2, "passed": False,
         "step_converged": "True", "screen_giant_swing": 0.0, "screen_rotating": 0.12},
        {"changes": "spins", "distance": 0.2, "stage": 1, "passed": False},
    ]  # fmt: skip
    assert search.pick(screened)["changes"] == "medium"  # converged, rotates the most


def test_a_search_tables_every_candidate_and_stops_at_the_first_failed_stage(tmp_path):
    # 1.5 N m servos: random actions spin the robot round (GIANT_SWING.md), so the
    # criterion-2 screen fails and nothing more is run; short episodes keep it cheap.
    spec = {"base": {"episode_steps": 200},
            "candidates": [{"servo_torque_limit": 1.5}, {"servo_torque_limit": 0.4}]}  # fmt: skip
    out = tmp_path / "search.csv"
    rows = search.run(spec, out, log=lambda line: None, screen_random=20, screen_trials=2,
                      screen_episodes=2)  # fmt: skip
    assert [r["stage"] for r in rows] == [1, 2]
    assert rows[0]["failed"] == "2 (screen)" and rows[0]["random_no_rotation"] < 0.9
    assert rows[1]["failed"] == "5 (screen)" and rows[1]["random_no_rotation"] >= 0.9
    lines = out.read_text().splitlines()
    assert len(lines) == 3 and lines[0].startswith("candidate,changes")
    # Run again: the candidates already tabled are not run again.
    again = search.run(spec, out, log=lambda line: None, screen_random=20)
    assert len(again) == 2 and len(out.read_text().splitlines()) == 3


def test_the_baselines_parameters_are_knobs_too():
    items = search.candidates({"candidates": [{"agent.gamma": 0.95, "servo_torque_limit": 0.8}]})
    assert items == [{"agent.gamma": 0.95, "servo_torque_limit": 0.8}]
    with pytest.raises(ConfigError, match=r"agent.gamma=1.5 is out of range"):
        search.candidates({"candidates": [{"agent.gamma": 1.5}]})
    assert search.distance(search.TODAY, agent={"gamma": 0.9}) == 0
    assert search.distance(search.TODAY, agent={"gamma": 0.99}) > 0


def test_today_is_the_hard_variant_whatever_the_defaults():
    from pathlib import Path

    from omegaconf import OmegaConf

    from lsq.swing.search import KNOBS

    path = (
        Path(__file__).resolve().parents[1] / "config" / "hydra" / "task" / "giant_swing_hard.yaml"
    )
    hard = OmegaConf.to_container(OmegaConf.load(path))
    for key in [k for k in KNOBS if not k.startswith("agent.")]:
        assert getattr(search.TODAY, key) == hard[key], key
    assert (search.TODAY.timestep, search.TODAY.integrator) == (0.005, "implicitfast")


def test_today_is_the_hard_domain_in_every_knob():
    """The search's distances are from the domain before the search (giant_swing_hard), in
    every knob and choice: not from GiantSwingTaskConfig's defaults, which the passes move
    (the third moved state_angle and include_posture, which TODAY had not pinned)."""
    from tests.test_swing_config import HARD

    for key in [*search.CHOICES, *(k for k in search.KNOBS if not k.startswith("agent."))]:
        assert getattr(search.TODAY, key) == HARD[key], key
