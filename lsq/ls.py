"""The loosely symmetric (LS) model of Shinohara et al. (2007), docs/methods.md section 1.

A 2x2 contingency table counts wins and losses of a target option against a reference:

    |            | win | loss |
    |------------|-----|------|
    | target     |  a  |  b   |
    | reference  |  c  |  d   |

    LS(a, b, c, d) = (a + h(b, d)) / (a + b + h(a, c) + h(b, d)),    h(x, y) = x y / (x + y)

with h(x, y) = 0 when x + y = 0.  When a + b = 0 the target is untried and LS is NaN;
agents never evaluate it there, because every agent tries untried options first.

LS is invariant to scaling the table, lies in [0, 1], and with c = d = 0 it is the
target's win rate a / (a + b).  On probabilities alone (a = p, b = 1 - p, c = q,
d = 1 - q) LS keeps the order of p and q, so greedy-on-LS equals greedy-on-the-mean:
LS explores only through the sample sizes (the counts a + b and c + d), which is why
LS-Q weights its tables by visit counts.
"""

from __future__ import annotations

import numpy as np


def h(x, y) -> np.ndarray:
    """Return x y / (x + y), elementwise with broadcasting, and 0 where x + y = 0."""
    x = np.asarray(x, dtype=np.float64)
    total = x + y
    return np.divide(x * y, total, out=np.zeros_like(total), where=total != 0)


def ls(a, b, c, d) -> np.ndarray:
    """Return LS(a, b, c, d) elementwise with broadcasting; NaN where a + b = 0."""
    a = np.asarray(a, dtype=np.float64)
    h_bd = h(b, d)
    numerator = a + h_bd
    tried = a + b
    denominator = tried + h(a, c) + h_bd
    return np.divide(
        numerator, denominator, out=np.full_like(denominator, np.nan), where=tried != 0
    )
