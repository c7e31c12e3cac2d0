"""dm_control's acrobot as a task: config, discretiser, success metric, learning loop,
calibration and its place in the plan (the lockstep engine: test_acrobot_engine.py)."""

from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
import yaml
from omegaconf import OmegaConf

from lsq.acrobot import AcrobotTaskConfig
from lsq.acrobot.config import SCHEMAS
from lsq.acrobot.discretise import angle_bin, discretise, n_states
from lsq.metrics import EpisodeAccumulator
from lsq.run import config as lsq_config
from lsq.run.plan import Plan
from lsq.seeding import trial_seeds
from lsq.validation import ConfigError

REPO = Path(__file__).resolve().parents[1]
YAML = REPO / "config" / "hydra" / "task" / "acrobot.yaml"


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("shoulder_bins", 1, "task.shoulder_bins=1 is out of range"),
        ("elbow_bins", 0, "task.elbow_bins=0 is out of range"),
        ("torques", [], r"task.torques=\[\] is empty"),
        ("torques", [0.0, 2.0], "task.torques=2.0 is out of range"),
        ("suite_task", "balance", "task.suite_task='balance' is not one of"),
        ("initial_state", "upright", "task.initial_state='upright' is not one of"),
        ("loop_max_period", 400, "task.loop_max_period=400 is out of range"),
        ("random_episodes", 500, "task.random_episodes=500 is out of range"),
        ("greedy_evaluations", -1, "task.greedy_evaluations=-1 is out of range"),
    ],
)
def test_bad_values_are_refused_naming_the_key(key, value, message):
    with pytest.raises(ConfigError, match=message):
        AcrobotTaskConfig(**{key: value})


def test_yaml_lists_every_field_with_its_default_and_the_schema_is_registered():
    raw = OmegaConf.to_container(OmegaConf.load(YAML))
    assert raw.pop("defaults") == ["base_acrobot", "_self_"]
    assert list(raw) == [f.name for f in fields(AcrobotTaskConfig)]
    defaults = AcrobotTaskConfig()
    for key, value in raw.items():
        assert value == getattr(defaults, key), key
    assert {"task": {"acrobot": AcrobotTaskConfig}} == SCHEMAS
    assert lsq_config.schemas()["task"]["acrobot"] is AcrobotTaskConfig


def test_composed_config_is_validated_before_any_job():
    cfg = lsq_config.compose(["task=acrobot", "agent=ls_q", "task.shoulder_bins=6"])
    trial = lsq_config.to_trial(cfg)
    assert (trial.task.shoulder_bins, trial.task.success_steps) == (6, 3)
    with pytest.raises(ConfigError, match="task.elbow_bins=1"):
        lsq_config.to_trial(lsq_config.compose(["task=acrobot", "agent=ls_q", "task.elbow_bins=1"]))
    with pytest.raises(ConfigError, match="cannot run on task='acrobot'"):
        lsq_config.to_trial(lsq_config.compose(["task=acrobot", "agent=ls"]))


def test_discretiser_bins_from_hanging_and_velocity_signs():
    cfg = AcrobotTaskConfig(shoulder_bins=4, elbow_bins=3)
    assert n_states(cfg) == 4 * 3 * 4
    assert n_states(AcrobotTaskConfig(velocity_sign=False)) == 144
    # hanging (q_shoulder = pi): the upper arm's angle from hanging is 0, bin 4 / 2
    np.testing.assert_array_equal(angle_bin([-np.pi, -0.1, 0.0, np.pi - 1e-9], 4), [0, 1, 2, 3])
    state = discretise(cfg, np.pi, 0.0, 0.5, -0.5)
    assert state == ((2 * 3 + 1) * 2 + 1) * 2 + 0
    every = discretise(
        cfg, np.linspace(-10, 10, 1001), np.linspace(10, -10, 1001), np.ones(1001), -np.ones(1001)
    )
    assert every.min() >= 0 and every.max() < n_states(cfg)


def test_success_needs_a_sustained_run_at_the_target_and_breaks_loops():
    acc = EpisodeAccumulator(3, 1, window=4, max_period=2, success_steps=3)
    hits = np.array([[0, 1, 1], [1, 1, 1], [0, 0, 1], [1, 1, 0], [0, 1, 0]], dtype=bool)
    zeros = np.zeros(3, dtype=int)
    for row in hits:
        acc.update(zeros, zeros, np.zeros(3), np.zeros(3), at_target=row)
    result = acc.result()
    np.testing.assert_array_equal(result.longest_at_target, [1, 2, 3])
    np.testing.assert_array_equal(result.success, [False, False, True])
    np.testing.assert_array_equal(result.first_target_step, [1, 0, 0])
    # every trial repeats one (state, action): periodic; the target in the window (the
    # last 4 steps) unflags it, so only a trial without a hit there would be stagnant
    assert not result.stagnant.any()
    plain = EpisodeAccumulator(1, 1, window=4, max_period=2)
    for _ in range(5):
        plain.update([0], [0], [0.0], [0.0])
    assert plain.result().stagnant.all() and plain.result().success is None
    assert "success" not in plain.result().as_dict()


def test_learning_loop_runs_the_acrobot_with_its_own_columns():
    from lsq.td import learn
    from lsq.td.config import LSQConfig

    task = AcrobotTaskConfig(
        episodes=3, episode_steps=120, greedy_evaluations=1, loop_window=60, loop_max_period=30
    )
    table = learn.run_chunk(task, LSQConfig(), trial_seeds(7, 0, 3), [0, 1, 2])
    assert len(table) == 9
    for column in ("reward", "q_change", "stagnant", "loop_period", "success", "greedy_success"):
        assert column in table
    for column in ("rotations", "giant_swing", "greedy_rotations", "greedy_giant_swing"):
        assert column not in table
    assert table["greedy_success"].notna().sum() == 3  # after the last episode only
    # a trial's rows do not depend on its chunk
    alone = learn.run_chunk(task, LSQConfig(), trial_seeds(7, 1, 1), [1])
    pd_equal = table[table["trial"] == 1].reset_index(drop=True)
    assert pd_equal.equals(alone)


def test_random_initial_states_come_from_the_initial_stream():
    from lsq.td import learn
    from lsq.td.config import QEpsilonGreedyConfig

    task = AcrobotTaskConfig(episodes=2, episode_steps=50, initial_state="random")
    result = learn.simulate(
        task, QEpsilonGreedyConfig(), trial_seeds(3, 0, 2), [0, 1],
        record_trials=[0, 1], record_episodes=[0, 1],
    )  # fmt: skip
    starts = result.trajectories[result.trajectories["step"] == 0]
    assert len(starts) == 4 and starts["qpos_shoulder"].nunique() == 4
    assert (starts["qvel_shoulder"] == 0).all() and starts["qpos_shoulder"].abs().max() <= np.pi


def test_calibration_quick_run_reports_every_criterion(tmp_path):
    from lsq.studies import acrobot_calibration as calibrate

    out = tmp_path / "calibration.json"
    result = calibrate.main(["--quick", "--json", str(out)])
    assert set(result) == {"config", "random_torques", "pumping_controller", "q_learning"}
    assert result["random_torques"]["episodes"] == 16
    assert set(result["pumping_controller"]) == {"hanging", "random_starts"}
    assert len(result["q_learning"]["grid"]) == 2
    assert out.exists()


def test_pumping_controller_reaches_the_target_from_hanging():
    from lsq.acrobot.controller import pump
    from lsq.acrobot.engine import LockstepEngine

    cfg = AcrobotTaskConfig()
    reached = 0
    with LockstepEngine(cfg, 1) as engine:
        engine.reset()
        for _ in range(cfg.episode_steps):
            reached += int(engine.step(pump(cfg, engine.state)).at_target[0])
    assert reached >= cfg.success_steps


def test_the_experiment_is_a_negative_control_judging_no_claim():
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    plan = Plan(config, "smoke", validate=False)
    acrobot = plan.experiments["acrobot"]
    # the main experiment's agents at their defaults, from hanging; judged by the
    # standard tasks' learnability criterion, and by no claim
    assert set(acrobot.conditions) == {"q_egreedy", "q_softmax", "ls_q", "ucb_q"}
    assert acrobot.spec["learnable"] == {"agent": "q_egreedy"}
    assert "task.initial_state=hanging" in acrobot.spec["trial"]
    assert not [k for k, c in config["claims"].items() if "acrobot" in c["experiments"]]
    # the standard tasks' claims time the first success
    standard = {k: c for k, c in config["claims"].items() if c["experiments"][0] in STANDARD}
    assert len(standard) == 8
    assert all(c["first"] == "first_success_episode" for c in standard.values())


STANDARD = ("acrobot_v1", "cartpole")


def test_a_claims_first_summary_must_exist_in_its_experiments_analysis():
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    config["claims"]["ls_q_learns_faster_acrobot_v1"]["first"] = "first_swing_episode"
    with pytest.raises(ConfigError, match="first='first_swing_episode' is not a summary"):
        Plan(config, "smoke", validate=False)


def test_a_claims_problem_must_be_run_and_cuts_its_evidence():
    from lsq.analysis import claims

    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    claim = {**config["claims"]["ls_q_learns_faster_acrobot_v1"], "problem": "hanging"}
    config["claims"]["ls_q_learns_faster_acrobot_v1"] = {**claim, "problem": "upright"}
    with pytest.raises(ConfigError, match="problem='upright' is not a problem"):
        Plan(config, "smoke", validate=False)
    import pandas as pd

    frame = pd.DataFrame({"problem": ["hanging", "suite_start"], "metric": ["a", "a"]})
    evidence = {"acrobot_v1": claims.Evidence("acrobot_v1", "acrobot_v1", frame, frame, frame)}
    cut = claims.on_problem(claim, evidence)["acrobot_v1"]
    assert cut.tests["problem"].tolist() == cut.final["problem"].tolist() == ["hanging"]
    assert claims.on_problem({**claim, "problem": None}, evidence) is evidence
