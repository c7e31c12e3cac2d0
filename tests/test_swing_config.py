"""The giant-swing config: validation, the Hydra YAML, derived values."""

from dataclasses import fields
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from lsq.swing.config import SCHEMAS, GiantSwingTaskConfig
from lsq.validation import ConfigError

YAML = Path(__file__).resolve().parents[1] / "config" / "hydra" / "task" / "giant_swing.yaml"


def test_defaults_are_the_documented_starting_point():
    cfg = GiantSwingTaskConfig()
    assert cfg.name == "giant_swing"
    assert (cfg.arm_length, cfg.torso_length, cfg.leg_length) == (0.12, 0.13, 0.15)
    assert cfg.substeps == 4  # RK4 at 12.5 ms, 0.05-s control period (docs: timestep study)
    assert GiantSwingTaskConfig(timestep=0.005).substeps == 10
    assert GiantSwingTaskConfig(control_period=0.1, timestep=0.005).substeps == 20
    assert cfg.body_length == pytest.approx(0.40)
    assert {"task": {"giant_swing": GiantSwingTaskConfig}} == SCHEMAS


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("bar_angle_bins", 0, "task.bar_angle_bins=0 is out of range"),
        ("timestep", 0.06, "task.timestep=0.06 is out of range"),
        ("integrator", "leapfrog", "task.integrator='leapfrog' is not one of"),
        ("reward", "speed", "task.reward='speed' is not one of"),
        ("control_period", 0.055, "not a whole number"),
        ("servo_torque_limit", -1.0, "task.servo_torque_limit=-1.0 is out of range"),
        ("random_episodes", 500, "task.random_episodes=500 is out of range"),
    ],
)
def test_out_of_range_values_are_rejected_with_the_key(key, value, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(")):
        GiantSwingTaskConfig(**{key: value})


def test_yaml_lists_every_field_with_its_default():
    raw = OmegaConf.to_container(OmegaConf.load(YAML))
    assert raw.pop("defaults") == ["base_giant_swing", "_self_"]
    defaults = GiantSwingTaskConfig()
    assert list(raw) == [f.name for f in fields(GiantSwingTaskConfig)]
    for key, value in raw.items():
        assert value == getattr(defaults, key), key


def test_structured_config_rejects_unknown_keys_and_validates():
    base = OmegaConf.structured(GiantSwingTaskConfig)
    with pytest.raises(Exception, match="no_such_key"):
        OmegaConf.merge(base, {"no_such_key": 1})
    merged = OmegaConf.merge(base, {"bar_angle_bins": 0})
    with pytest.raises(ConfigError, match="task.bar_angle_bins=0"):
        OmegaConf.to_object(merged)


# The domain as shipped before issue 12's recalibration (docs/giant_swing.md): the
# giant_swing_hard variant must keep exactly these values whatever the defaults become.
HARD = dict(
    arm_length=0.12, torso_length=0.13, leg_length=0.15, arm_mass=0.15, torso_mass=0.5,
    leg_mass=0.35, bar_damping=0.002, joint_damping=0.005, servo_kp=2.0, servo_kv=0.05,
    servo_torque_limit=0.4, timestep=0.005, integrator="implicitfast", control_period=0.1,
    shoulder_targets_deg=[-60.0, 0.0, 60.0], hip_targets_deg=[-90.0, 0.0, 45.0],
    reward="height", state_angle="hands", bar_angle_bins=12, velocity_sign=True,
    bar_speed_edges=[], include_posture=True,
    episode_steps=1000, episodes=100, random_episodes=1, greedy_evaluations=0,
)  # fmt: skip


def test_hard_variant_keeps_the_domain_as_it_was_and_composes():
    raw = OmegaConf.to_container(OmegaConf.load(YAML.with_name("giant_swing_hard.yaml")))
    assert raw.pop("defaults") == ["base_giant_swing", "_self_"]
    assert list(raw) == [f.name for f in fields(GiantSwingTaskConfig)]
    assert raw.pop("name") == "giant_swing"
    assert raw == HARD
    from lsq.run import config as lsq_config

    lsq_config.register()
    with lsq_config.composer() as compose:
        task = lsq_config.to_trial(compose(["task=giant_swing_hard", "agent=q_egreedy"])).task
    assert task == GiantSwingTaskConfig(**HARD)
