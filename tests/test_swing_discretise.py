"""The tabular state: uniform angle bins x velocity sign x speed class x posture, of the
hands' angle or of the bar-to-toe line."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.discretise import (
    Discretiser,
    angle_bin,
    discretise,
    n_states,
    toe_angle,
    toe_angle_rate,
)
from lsq.swing.engine import LockstepEngine
from lsq.validation import ConfigError


def test_state_count():
    assert n_states(GiantSwingTaskConfig()) == 12 * 2  # the default leaves the posture out
    assert n_states(GiantSwingTaskConfig(include_posture=True)) == 12 * 2 * 9
    assert n_states(GiantSwingTaskConfig(include_posture=False)) == 24
    assert n_states(GiantSwingTaskConfig(velocity_sign=False, include_posture=False)) == 12
    assert n_states(GiantSwingTaskConfig(bar_speed_edges=[2.0, 8.0], include_posture=True)) == (
        12 * 2 * 3 * 9
    )


def test_bins_are_uniform_and_wrap():
    cfg = GiantSwingTaskConfig()
    width = 2 * np.pi / 12
    centres = -np.pi + width * (np.arange(12) + 0.5)
    np.testing.assert_array_equal(angle_bin(cfg, centres), np.arange(12))
    np.testing.assert_array_equal(angle_bin(cfg, centres + 4 * np.pi), np.arange(12))
    assert angle_bin(cfg, 0.0) == 6 and angle_bin(cfg, -1e-9) == 5
    assert angle_bin(cfg, np.pi) == 0


def test_index_layout():
    cfg = GiantSwingTaskConfig(include_posture=True)
    assert discretise(cfg, 0.0, 1.0, 4) == (6 * 2 + 1) * 9 + 4
    assert discretise(cfg, 0.0, -1.0, 4) == (6 * 2 + 0) * 9 + 4


def test_speed_classes_count_the_edges_at_or_below_the_speed():
    cfg = GiantSwingTaskConfig(bar_speed_edges=[2.0, 8.0], include_posture=True)
    # (angle bin 6, velocity class, speed class) * 9 postures + posture 4
    assert discretise(cfg, 0.0, 1.0, 4) == ((6 * 2 + 1) * 3 + 0) * 9 + 4
    assert discretise(cfg, 0.0, -2.0, 4) == ((6 * 2 + 0) * 3 + 1) * 9 + 4
    assert discretise(cfg, 0.0, 7.9, 4) == ((6 * 2 + 1) * 3 + 1) * 9 + 4
    assert discretise(cfg, 0.0, -8.0, 4) == ((6 * 2 + 0) * 3 + 2) * 9 + 4


@pytest.mark.parametrize(
    ("edges", "message"),
    [([8.0, 2.0], "strictly increasing"), ([0.0], "bar_speed_edges=0.0 is out of range")],
)
def test_bad_speed_edges_are_refused(edges, message):
    with pytest.raises(ConfigError, match=message):
        GiantSwingTaskConfig(bar_speed_edges=edges)


def test_unknown_state_angle_is_refused():
    with pytest.raises(ConfigError, match="task.state_angle='hips' is not one of"):
        GiantSwingTaskConfig(state_angle="hips")


def test_toe_angle_is_the_bar_angle_of_a_straight_body_and_its_rate_the_derivative():
    lengths = (0.12, 0.13, 0.15)
    straight = np.array([[0.3, 0.0, 0.0], [-2.0, 0.0, 0.0]])
    np.testing.assert_allclose(toe_angle(straight, lengths)[0], [0.3, -2.0])
    # piked at the hip by 90 deg, hanging: the toe is ahead of the bar-hip line
    bent = np.array([0.0, 0.0, np.pi / 2])
    assert toe_angle(bent, lengths)[0] == pytest.approx(np.arctan2(0.15, 0.25))
    # the rate is d/dt of the angle along any smooth path (central differences)
    t = np.linspace(0.0, 1.0, 2001)
    q = np.stack([2.0 * np.sin(3 * t), 1.2 * np.cos(5 * t), 0.8 * t], axis=1)
    dq = np.stack([6.0 * np.cos(3 * t), -6.0 * np.sin(5 * t), 0.8 + 0 * t], axis=1)
    angle = np.unwrap(toe_angle(q, lengths)[0])
    numeric = np.gradient(angle, t)
    np.testing.assert_allclose(toe_angle_rate(q, dq, lengths)[1:-1], numeric[1:-1], atol=2e-3)


def test_the_toe_state_is_built_from_the_toe_angle_of_the_physics_state():
    cfg = GiantSwingTaskConfig(state_angle="toe", bar_speed_edges=[5.0])
    lengths = (cfg.arm_length, cfg.torso_length, cfg.leg_length)
    rng = np.random.default_rng(3)
    with LockstepEngine(cfg, 4) as engine:
        engine.reset()
        for _ in range(60):
            actions = rng.integers(engine.n_actions, size=4)
            out = engine.step(actions)
            qpos, qvel = engine.state[:, 1:4], engine.state[:, 4:7]
            angle, rate = toe_angle(qpos, lengths)[0], toe_angle_rate(qpos, qvel, lengths)
            np.testing.assert_array_equal(out.states, discretise(cfg, angle, rate, actions))
    # and the hands' state is not the toe's: the two readings differ on this run
    hands = discretise(GiantSwingTaskConfig(bar_speed_edges=[5.0]), out.bar_angle,
                       out.bar_velocity, actions)  # fmt: skip
    assert (hands != out.states).any()


@given(
    st.lists(st.floats(-50, 50), min_size=1, max_size=20),
    st.booleans(),
    st.booleans(),
    st.sampled_from([[], [0.5], [0.3, 0.9]]),
)
def test_inplace_discretiser_matches_and_stays_in_range(angles, velocity_sign, posture, edges):
    cfg = GiantSwingTaskConfig(
        velocity_sign=velocity_sign, include_posture=posture, bar_speed_edges=edges
    )
    angles = np.array(angles)
    velocities = np.sin(angles * 7)
    postures = np.arange(len(angles)) % 9
    expected = discretise(cfg, angles, velocities, postures)
    out = np.empty(len(angles), dtype=np.int64)
    Discretiser(cfg, len(angles))(angles, velocities, postures, out)
    np.testing.assert_array_equal(out, expected)
    assert ((out >= 0) & (out < n_states(cfg))).all()
