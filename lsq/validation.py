"""Range and choice checks for config dataclasses; errors name the key and the value.

Config dataclasses call these from ``__post_init__``; Hydra runs it when the composed
config is turned into objects (``OmegaConf.to_object``), before any simulation starts.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence


class ConfigError(ValueError):
    """A config value is out of range or not one of the allowed choices."""


def check_range(
    key: str,
    value: float,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> None:
    """Raise ConfigError unless ``value`` lies in the interval described (closed by default)."""
    ok = True
    if low is not None:
        ok &= value > low if low_open else value >= low
    if high is not None:
        ok &= value < high if high_open else value <= high
    if not ok:
        left = "(" if low_open else "["
        right = ")" if high_open else "]"
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        raise ConfigError(f"{key}={value!r} is out of range: must be in {left}{lo}, {hi}{right}")


def check_choice(key: str, value: str, choices: Iterable[str]) -> None:
    """Raise ConfigError unless ``value`` is one of ``choices``."""
    choices = sorted(choices)
    if value not in choices:
        raise ConfigError(f"{key}={value!r} is not one of {choices}")


def check_actions(
    key: str,
    values: Sequence[float],
    what: str,
    low: float | None = None,
    high: float | None = None,
) -> None:
    """Raise ConfigError unless ``values`` (a discrete action set: ``what``, e.g. "elbow
    torque") is non-empty, finite, within [low, high] where given, and without repeats."""
    values = list(values)
    if not values:
        raise ConfigError(f"{key}=[] is empty: give at least one {what}")
    for value in values:
        if not math.isfinite(value):
            raise ConfigError(f"{key}={values!r} holds a non-finite value")
        check_range(key, value, low, high)
    if len(set(values)) != len(values):
        raise ConfigError(f"{key}={values!r} repeats a value")


def check_loop_detector(task) -> None:
    """Check the stagnant-loop detector's window and longest period (``lsq.metrics``), in
    control steps: a period fits twice in the window."""
    check_range("task.loop_window", task.loop_window, 2, None)
    check_range("task.loop_max_period", task.loop_max_period, 1, task.loop_window // 2)


def check_episode_protocol(task) -> None:
    """Check the learning protocol both lockstep tasks share (``lsq.td.learn``): control steps
    per episode, episodes per trial, leading random episodes, greedy evaluation episodes."""
    check_range("task.episode_steps", task.episode_steps, 1, None)
    check_range("task.episodes", task.episodes, 1, None)
    check_range("task.random_episodes", task.random_episodes, 0, task.episodes)
    check_range("task.greedy_evaluations", task.greedy_evaluations, 0, task.episodes)


def check_reward_bounds(bounds) -> tuple[float, float]:
    """Return the declared reward bounds (low, high) of a task configured by the user
    (``task=gymnasium``, ``task=dm_suite``): two finite numbers, low < high."""
    if bounds is None or len(bounds) != 2:
        raise ConfigError(
            f"task.reward_bounds={bounds!r}: declare [low, high] of one step's reward"
        )
    low, high = (float(b) for b in bounds)
    if not (math.isfinite(low) and math.isfinite(high)) or low >= high:
        raise ConfigError(f"task.reward_bounds={list(bounds)!r}: need finite low < high")
    return low, high
