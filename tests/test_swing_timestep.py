"""The physics-timestep study: its intervals and its agreement rule."""

import numpy as np
import pytest

from lsq.studies import swing_timestep as timestep


def test_wilson_interval_contains_the_proportion_and_narrows_with_n():
    low, high = timestep.wilson(95, 100)
    assert low < 0.95 < high and high <= 1.0
    low_big, high_big = timestep.wilson(950, 1000)
    assert high_big - low_big < high - low
    assert timestep.wilson(0, 50)[0] == pytest.approx(0.0, abs=1e-12)


def _row(no_rotation_ci, median_ci, first, reward_ci, amplitude):
    return {
        "stability": {"diverged": None},
        "random": {"no_rotation_ci": no_rotation_ci, "amplitude_median_ci_deg": median_ci},
        "controller": {"first_rotation_s": first},
        "learning": {"final_reward_ci": reward_ci},
        "_amplitude": amplitude,
    }


def test_agreement_needs_every_statistic_within_the_finest_steps():
    rng = np.random.default_rng(0)
    finest = _row((0.97, 1.0), (100, 115), 18.9, (158, 179), rng.normal(108, 20, 200))
    same = _row((0.96, 0.99), (104, 118), 18.0, (165, 185), rng.normal(110, 20, 200))
    assert timestep.agreement(same, finest)["agrees"]
    # today's 5 ms against 2.5 ms (docs/giant_swing.md): nothing overlaps
    off = _row((0.92, 0.98), (128, 141), 17.3, (186, 209), rng.normal(135, 20, 200))
    verdict = timestep.agreement(off, finest)
    assert not verdict["agrees"]
    assert not verdict["amplitude_median"] and not verdict["amplitude_ks"]
    assert not verdict["learning"] and verdict["no_rotation"]
    late = _row((0.96, 0.99), (104, 118), 21.0, (165, 185), rng.normal(110, 20, 200))
    assert not timestep.agreement(late, finest)["controller"]  # 2.1 s > 10% of 18.9 s


def test_a_controller_that_rotates_at_neither_step_agrees():
    rng = np.random.default_rng(2)
    finest = _row((0.98, 1.0), (83, 88), None, (145, 165), rng.normal(86, 10, 200))
    coarse = _row((0.98, 1.0), (82, 87), None, (141, 157), rng.normal(85, 10, 200))
    assert timestep.agreement(coarse, finest)["controller"]
    rotating = _row((0.98, 1.0), (82, 87), 20.0, (141, 157), rng.normal(85, 10, 200))
    assert not timestep.agreement(rotating, finest)["controller"]


def _full_row(no_rotation, median, spread, reward, stable=True):
    """A study row with estimates and CIs: (estimate, (low, high)) each."""
    return {
        "stability": {"diverged": None if stable else "NaN"},
        "random": {
            "no_rotation_fraction": no_rotation[0],
            "no_rotation_ci": no_rotation[1],
            "amplitude_quartiles_deg": [median[0] - 10, median[0], median[0] + 10],
            "amplitude_median_ci_deg": median[1],
        },
        "controller": {"first_rotation_s": 7.0},
        "controller_spread": {
            "first_rotation_median_s": spread[0],
            "first_rotation_median_ci_s": spread[1],
        },
        "learning": {"final_reward": reward[0], "final_reward_ci": reward[1]},
    }


def test_the_difference_z_comes_from_the_two_cis_widths():
    # CIs (8, 12) and (12, 16): standard errors 2 / 1.96 each, difference 4
    assert timestep._z(14.0, (12, 16), 10.0, (8, 12)) == pytest.approx(
        4 / np.hypot(2, 2) * timestep.Z_95
    )
    assert timestep._z(1.0, (1.0, 1.0), 1.0, (1.0, 1.0)) == 0.0
    assert timestep._z(0.9, (0.9, 0.9), 1.0, (1.0, 1.0)) == float("inf")


def test_overlapping_cis_can_still_differ_by_the_test_rule():
    finest = _full_row((1.0, (0.98, 1.0)), (95, (93, 99)), (9.6, (9.2, 10.1)), (392, (362, 420)))
    # the third study's 16.7 ms: every CI overlaps, but the reward and amplitude differ
    marginal = _full_row(
        (1.0, (0.98, 1.0)), (89.5, (87.6, 94)), (9.8, (9.4, 10.2)), (334, (301, 367))
    )
    checks = {k: True for k in ("stable", "no_rotation", "amplitude_median", "amplitude_ks")}
    verdict = timestep.spread_agreement(
        marginal, finest, {**checks, "controller": False, "learning": True}
    )
    assert verdict["controller_spread"] and verdict["agrees_ci"]
    assert not verdict["agrees_test"]
    assert verdict["difference_z"]["learning"] > 1.96
    close = _full_row((1.0, (0.98, 1.0)), (95.2, (92, 98)), (9.9, (9.5, 10.4)), (387, (357, 415)))
    verdict = timestep.spread_agreement(
        close, finest, {**checks, "controller": False, "learning": True}
    )
    assert verdict["agrees_test"] and verdict["agrees_ci"]
    # a spread whose CI misses the finest step's fails both rules
    late = _full_row((1.0, (0.98, 1.0)), (95.2, (92, 98)), (12.0, (11.5, 12.5)), (387, (357, 415)))
    verdict = timestep.spread_agreement(
        late, finest, {**checks, "controller": True, "learning": True}
    )
    assert (
        not verdict["controller_spread"] and not verdict["agrees_ci"] and not verdict["agrees_test"]
    )
