"""Episode metrics: rotations, first giant swing, amplitude and the stagnant-loop flag."""

import numpy as np
import pytest

from lsq.metrics import (
    EpisodeAccumulator,
    count_rotations,
    episode_metrics,
    giant_window_steps,
    loop_matches,
)

TWO_PI = 2 * np.pi


def _column(*angles):
    return np.array(angles, dtype=float)[:, None]


def test_rotations_count_bottom_to_bottom_in_both_directions():
    forward, backward = count_rotations(_column(1, 3, 4, 5.5, 6.5, 8, 10, 12.7, 13))
    assert (forward[0], backward[0]) == (2, 0)
    forward, backward = count_rotations(_column(-2, -4, -6.5, -7))
    assert (forward[0], backward[0]) == (0, 1)


def test_going_over_the_top_and_falling_back_is_no_rotation():
    # Over the top (pi) but back before the next bottom (2 pi), then down past 0.
    forward, backward = count_rotations(_column(2, 3.5, 5, 3.5, 1, -1, -2))
    assert (forward[0], backward[0]) == (0, 0)
    # Forward round to 2 pi, then back over the top to 0: one each way.
    forward, backward = count_rotations(_column(3, 5, 6.4, 5, 3, 1, -0.1))
    assert (forward[0], backward[0]) == (1, 1)


def test_first_swing_step_and_amplitude():
    angles = np.array([[0.5, 0.5], [2.0, 1.0], [4.0, 2.5], [6.5, 2.0], [7.0, 1.0]])
    steps = len(angles)
    zeros = np.zeros((steps, 2), dtype=int)
    metrics = episode_metrics(
        zeros, zeros, np.ones((steps, 2)), angles, n_actions=9, window=4, max_period=2
    )
    np.testing.assert_array_equal(metrics.first_swing_step, [3, -1])
    np.testing.assert_array_equal(metrics.rotations, [1, 0])
    assert metrics.max_amplitude[0] == pytest.approx(TWO_PI - 4.0)  # |wrap(4.0)|
    assert metrics.max_amplitude[1] == pytest.approx(2.5)
    np.testing.assert_array_equal(metrics.total_reward, [5, 5])


def _loop_episode(period, steps=300, noise=0.0, rotate=False, seed=0):
    rng = np.random.default_rng(seed)
    cycle = rng.integers(200, size=period)
    states = np.tile(cycle, steps // period + 1)[:steps]
    actions = states % 9
    flip = rng.random(steps) < noise
    actions = np.where(flip, (actions + 1) % 9, actions)
    t = np.arange(steps)
    angles = 0.1 * t if rotate else 2.0 * np.sin(t * 2 * np.pi / max(period, 2))
    return states[:, None], actions[:, None], np.zeros((steps, 1)), angles[:, None]


def test_stagnant_loop_detected_with_its_period():
    metrics = episode_metrics(*_loop_episode(12), n_actions=9)
    assert metrics.stagnant[0] and metrics.loop_period[0] == 12
    assert metrics.loop_match[0] == 1.0


def test_loop_tolerates_a_few_exploratory_actions_but_not_many():
    assert episode_metrics(*_loop_episode(10, noise=0.03), n_actions=9).stagnant[0]
    strict = episode_metrics(*_loop_episode(10, noise=0.03), n_actions=9, min_match=1.0)
    assert not strict.stagnant[0]
    assert not episode_metrics(*_loop_episode(10, noise=0.5), n_actions=9).stagnant[0]


def test_aperiodic_or_rotating_sequences_are_not_stagnant():
    rng = np.random.default_rng(1)
    states = rng.integers(200, size=(300, 1))
    args = states, states % 9, np.zeros((300, 1)), np.zeros((300, 1))
    assert not episode_metrics(*args, n_actions=9).stagnant[0]
    rotating = episode_metrics(*_loop_episode(12, rotate=True), n_actions=9)
    assert rotating.loop_period[0] == 12 and not rotating.stagnant[0]
    too_long = episode_metrics(*_loop_episode(80), n_actions=9)
    assert not too_long.stagnant[0]


def test_accumulator_resets_between_episodes():
    acc = EpisodeAccumulator(2, 9, window=4, max_period=2)
    zeros = np.zeros(2, dtype=int)
    for angle in (2.0, 4.0, 6.5):
        acc.update(zeros, zeros, np.ones(2), np.full(2, angle), q_change=np.ones(2))
    assert acc.result().rotations.tolist() == [1, 1]
    assert acc.result().q_change.tolist() == [3, 3]
    acc.reset()
    result = acc.result()
    assert result.rotations.tolist() == [0, 0] and result.steps.tolist() == [0, 0]
    assert result.first_swing_step.tolist() == [-1, -1]


def _rotating(steps, completions, backward=()):
    """Bar angles [steps, 1] completing forward rotations at the given steps (and backward
    ones at ``backward``), moving on between them without completing another."""
    knots_t, knots_a, turns = [-1], [0.0], 0
    for t in sorted([*completions, *backward]):
        way = -1 if t in backward else 1
        turns += way
        knots_t += [t - 1, t]  # just short of the bottom, then just past it
        knots_a += [TWO_PI * turns - 0.01 * way, TWO_PI * turns + 0.01 * way]
    knots_t.append(steps - 1)
    knots_a.append(knots_a[-1] + 1.0 * np.sign(knots_a[-1] or 1.0))
    return np.interp(np.arange(steps), knots_t, knots_a)[:, None]


def _giant(angles, **kwargs):
    steps = len(angles)
    zeros = np.zeros((steps, angles.shape[1]), dtype=int)
    return episode_metrics(zeros, zeros, np.zeros(zeros.shape), angles, n_actions=9, **kwargs)


def test_giant_swing_needs_a_rotation_in_every_window_of_the_last_quarter():
    # 1000 steps: the last quarter is steps 750-999, the window 100 steps.
    steady = _giant(_rotating(1000, range(40, 1000, 40)))
    assert steady.giant_swing[0] and steady.rotations[0] == 24
    # Gaps of exactly 100 steps are allowed (every 100-step window holds one), 101 are not.
    assert _giant(_rotating(1000, [700, 800, 900])).giant_swing[0] is np.True_
    assert not _giant(_rotating(1000, [700, 800, 901])).giant_swing[0]
    # The first completion must come within the quarter's first window, the last within
    # its last window.
    assert _giant(_rotating(1000, [849, 949])).giant_swing[0]
    assert not _giant(_rotating(1000, [850, 949])).giant_swing[0]
    assert not _giant(_rotating(1000, [760, 860, 899])).giant_swing[0]
    # Rotating early in the episode and stopping is not a giant swing at the end.
    stopped = _giant(_rotating(1000, range(40, 700, 40)))
    assert stopped.rotations[0] > 10 and not stopped.giant_swing[0]


def test_giant_swing_is_one_way_and_not_mere_swinging():
    both_ways = _rotating(1000, range(700, 1000, 50), backward=[880])
    assert _giant(both_ways).backward_rotations[0] == 1
    assert not _giant(both_ways).giant_swing[0]
    backward = -_rotating(1000, range(40, 1000, 40))
    result = _giant(backward)
    assert result.backward_rotations[0] == 24 and result.giant_swing[0]
    t = np.arange(1000)
    over_the_top = (3.5 * np.sin(t * 2 * np.pi / 30))[:, None]  # past pi and back, no rotation
    result = _giant(over_the_top)
    assert result.rotations[0] == 0 and result.max_amplitude[0] > 3.0
    assert not result.giant_swing[0]


def test_giant_swing_window_and_fraction_are_parameters():
    angles = _rotating(1000, [700, 760, 820, 880, 940])  # gaps 60, then 59 to the end
    assert _giant(angles).giant_swing[0]
    assert _giant(angles, giant_window=60).giant_swing[0]
    assert not _giant(angles, giant_window=59).giant_swing[0]
    assert not _giant(angles, giant_fraction=0.5).giant_swing[0]  # steps 500-699 idle
    # A quarter shorter than the window: one rotation in it is enough.
    short = _rotating(80, [70])
    assert _giant(short, window=20, max_period=5).giant_swing[0]
    assert not _giant(_rotating(80, [50]), window=20, max_period=5).giant_swing[0]
    with pytest.raises(ValueError, match="giant_window"):
        EpisodeAccumulator(1, 9, giant_window=0)
    assert giant_window_steps(0.1) == 100 and giant_window_steps(0.05) == 200


def test_giant_swing_per_trial_and_past_the_log_capacity():
    steps = 3000  # beyond the accumulator's initial log of 1024 steps
    angles = np.hstack([_rotating(steps, range(50, steps, 50)), _rotating(steps, [100, 2000])])
    result = _giant(angles)
    assert result.giant_swing.tolist() == [True, False]
    acc = EpisodeAccumulator(1, 9)
    acc.reset()
    assert not acc.result().giant_swing[0]


@pytest.mark.parametrize("trials", [1, 3, 40])  # every period at once, and one at a time
def test_loop_matches_are_each_periods_mean_exactly(trials):
    rng = np.random.default_rng(trials)
    base = rng.integers(0, 4, (200, trials))
    z = np.where(rng.random((200, trials)) < 0.7, np.tile(base[:7], (29, 1))[:200], base)
    expected = np.stack([(z[p:] == z[:-p]).mean(axis=0) for p in range(1, 51)])
    np.testing.assert_array_equal(loop_matches(z, 50), expected)
    assert (loop_matches(z, 50)[6] > loop_matches(z, 50)[0]).all()  # the period-7 pattern
