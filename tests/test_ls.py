"""The LS formula (docs/methods.md section 1): test vectors and its properties."""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from lsq.ls import h, ls

VECTORS = [
    ((1, 0, 60, 40), 0.5041322314049587),
    ((60, 40, 1, 0), 0.5941558441558442),
    ((3, 1, 2, 2), 0.6249999999999999),
    ((2, 2, 3, 1), 0.4545454545454545),
    ((5, 5, 0, 0), 0.5),
    ((0, 3, 4, 1), 0.2),
    ((10, 0, 0, 10), 1.0),
    ((0.3, 0.7, 0.6, 0.4), 0.38125),
]

count = st.floats(0, 1e6, allow_nan=False)
positive = st.floats(1e-3, 1e6, allow_nan=False)
probability = st.floats(0, 1, allow_nan=False)


@pytest.mark.parametrize(("table", "expected"), VECTORS)
def test_ls_matches_the_test_vectors(table, expected):
    assert float(ls(*table)) == pytest.approx(expected, abs=1e-12)


def test_h_is_zero_when_both_cells_are_zero_and_ls_of_an_untried_target_is_nan():
    assert float(h(0, 0)) == 0.0
    assert float(h(2, 2)) == 1.0
    assert np.isnan(ls(0, 0, 3, 1))


@given(count, count, count, count)
def test_ls_lies_in_the_unit_interval(a, b, c, d):
    if a + b > 0:
        assert 0.0 <= float(ls(a, b, c, d)) <= 1.0


@given(positive, count, count, count, st.floats(1e-3, 1e3))
def test_ls_is_invariant_to_scaling_the_table(a, b, c, d, k):
    assert float(ls(k * a, k * b, k * c, k * d)) == pytest.approx(float(ls(a, b, c, d)), rel=1e-9)


@given(positive, count)
def test_ls_without_a_reference_is_the_win_rate(a, b):
    assert float(ls(a, b, 0, 0)) == pytest.approx(a / (a + b), rel=1e-12)


@given(probability, probability)
def test_ls_on_probabilities_alone_keeps_their_order(p, q):
    assume(p == q or abs(p - q) > 1e-9)  # closer than that, float64 cannot resolve the order
    ls_p = float(ls(p, 1 - p, q, 1 - q))
    ls_q = float(ls(q, 1 - q, p, 1 - p))
    if p > q:
        assert ls_p > ls_q
    elif p == q:
        assert ls_p == ls_q


@given(st.lists(probability, min_size=2, max_size=8, unique=True))
def test_greedy_on_ls_of_probabilities_is_greedy_on_the_probabilities(probs):
    # each arm's reference is the pool of the others, its win rate their mean
    p = np.array(probs)
    assume(np.diff(np.sort(p)).min() > 1e-9)
    q = (p.sum() - p) / (len(p) - 1)
    assert np.argmax(ls(p, 1 - p, q, 1 - q)) == np.argmax(p)


@given(st.lists(st.tuples(positive, count, count, count), min_size=1, max_size=20))
def test_array_inputs_equal_elementwise_scalar_calls(tables):
    a, b, c, d = (np.array(column) for column in zip(*tables, strict=True))
    scalar = [float(ls(*table)) for table in tables]
    np.testing.assert_array_equal(ls(a, b, c, d), scalar)


def test_ls_broadcasts_a_column_against_a_row():
    a = np.array([[1.0], [3.0]])
    assert ls(a, 1.0, np.array([2.0, 0.0]), 2.0).shape == (2, 2)
