"""Numbers rounded to the precision their confidence interval supports.

An estimate is printed to the decimal place of the second significant digit of its 95%
CI's half-width (a half-width of 0.034 gives three decimals, of 3.4 one, of 340 none),
and its CI bounds to the same place.  A CI of zero width (every trial equal, or a width
that is only floating-point rounding: at most ``ROUNDING`` of the numbers' size) says
nothing about the precision: its numbers are printed to three significant digits, so
that 0 is "0 [0, 0]" and not "0.000000 [0.000000, 0.000000]".  p-values to two
significant digits, or "< 0.001".  Every estimate with its CI in the report and in the
judges' prose goes through :func:`estimate` (or :func:`with_ci`).
"""

from __future__ import annotations

import math

MAX_DECIMALS = 6
ROUNDING = 1e-9  # a half-width at most this fraction of the numbers' size is zero


def decimals(half_width: float) -> int:
    """Return the decimal places that show ``half_width`` to two significant digits."""
    if not math.isfinite(half_width) or half_width <= 0:
        return 2  # a degenerate CI (all trials equal) says nothing about the precision
    return int(min(MAX_DECIMALS, max(0, 1 - math.floor(math.log10(half_width)))))


def zero_width(mean: float, low: float, high: float) -> bool:
    """Return whether the CI has no width beyond floating-point rounding."""
    size = max(abs(mean), abs(low), abs(high), 1.0)
    return (high - low) / 2 <= ROUNDING * size


def estimate(mean: float, low: float, high: float, *, sign: bool = False) -> tuple[str, str, str]:
    """Return ``mean``, ``low`` and ``high`` as strings rounded to the CI's precision
    (``sign``: the estimate with its sign, "+" included)."""
    if not all(math.isfinite(x) for x in (mean, low, high)):
        return tuple("—" if not math.isfinite(x) else _significant(x) for x in (mean, low, high))
    if zero_width(mean, low, high):
        size = max(abs(mean), abs(low), abs(high), 1.0)
        m, lo, hi = (_significant(x, size) for x in (mean, low, high))
    else:
        places = decimals((high - low) / 2)
        m, lo, hi = (_signed(x, places) for x in (mean, low, high))
    if sign and not m.startswith("−") and float(m) != 0:
        m = "+" + m
    return m, lo, hi


def _significant(value: float, size: float = 1.0) -> str:
    """Return ``value`` to three significant digits without an exponent or trailing
    zeros; "0" where it is no bigger than rounding (``ROUNDING`` of ``size``)."""
    if abs(value) <= ROUNDING * size:
        return "0"
    places = int(min(MAX_DECIMALS, max(0, 2 - math.floor(math.log10(abs(value))))))
    text = f"{value:.{places}f}"
    text = text.rstrip("0").rstrip(".") if "." in text else text
    return "0" if float(text) == 0 else text.replace("-", "−")


def _signed(value: float, places: int) -> str:
    text = f"{value:.{places}f}"
    return f"{0:.{places}f}" if float(text) == 0 else text.replace("-", "−")


def with_ci(mean: float, low: float, high: float, *, sign: bool = False) -> str:
    """Return "mean [low, high]" rounded to the CI's precision."""
    m, lo, hi = estimate(mean, low, high, sign=sign)
    return f"{m} [{lo}, {hi}]"


def p_value(p: float) -> str:
    """Return a p-value to two significant digits, "< 0.001" below 0.001."""
    if p is None or not math.isfinite(p):
        return "—"
    return "< 0.001" if p < 0.001 else f"{p:.2g}"
