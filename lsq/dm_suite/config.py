"""A dm_control suite task's parameters: one dataclass, usable as a Hydra structured config.

The suite fixes the task (``task.domain``, ``task.task``: ``dm_control.suite.load(domain,
task)``): its model, physics, start, reward, termination and time limit.  This config
declares what the tabular agents need and the suite does not say: the discrete actions
(values of its continuous action spec), the tabular state (uniform bins of chosen
observation components over declared bounds: the suite's observation specs have none),
the reward bounds, what counts as a success, and the protocol.  Everything is checked
against the task's own specs when the config becomes an object, before any job runs;
each error names the key.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lsq.protocol import LoopDetectorProtocol
from lsq.validation import ConfigError, check_range, check_reward_bounds

MAX_BINS = 360  # per observation component (a bound on the table, not a physical one)
MAX_STATES = 10_000_000  # the table's rows (Q is [trials, states, actions] in memory)
# The suite's tasks draw their random numbers from a numpy RandomState, seeded by an
# integer in [0, 2^32): every reset seed (and task.evaluation_seed) lies in it.
SEED_RANGE = 2**32
# The keys of one declared observation component (task.observation's entries).
COMPONENT_KEYS = ("key", "index", "bins", "low", "high")


@dataclass
class DmSuiteTaskConfig(
    LoopDetectorProtocol,
    # The stagnant-loop detector (lsq.metrics): its window and longest period, in steps.
    loop_window=100,
    loop_max_period=50,
    # The step limit (None: the suite's, its time limit over its control timestep).
    episode_steps=None,
):
    """A dm_control suite task, its declared actions, state, rewards and success."""

    name: str = "dm_suite"
    # The task: dm_control.suite.load(domain, task); any of suite.TASKS_BY_DOMAIN.
    domain: str = "pendulum"
    task: str = "swingup"
    # Discrete values of the action spec: a list of action vectors (each of the spec's
    # shape), or of numbers for a one-dimensional spec; each inside the spec's bounds.
    actions: list[Any] | None = None
    # The tabular state: a list of components, each {key, index, bins, low, high}: the
    # suite's observation key, the entry of it (its flat index; omitted for a one-entry
    # observation), and bins uniform bins of [low, high].  The state is their mixed-radix
    # index, the first component the most significant.  (Untyped, so that one override
    # can set the whole list.)
    observation: Any = None
    # The bounds [low, high] of one step's reward (LS-Q and UCB-Q normalise Q by them):
    # the suite's tolerance rewards lie in [0, 1] (lqr's, 1 - cost, has no lower bound).
    reward_bounds: list[float] = field(default_factory=lambda: [0.0, 1.0])
    # A step is at the target when its reward is at least this (the suite's rewards are
    # 1 inside a task's goal: a sparse task's only non-zero value); a success is
    # success_steps such steps in a row.
    success_reward: float = 1.0
    success_steps: int = 1
    # The seed of the greedy evaluations' reset (every evaluation from the same start).
    evaluation_seed: int = 0

    def __post_init__(self) -> None:
        spec = task_spec(self.domain, self.task)
        check_range("task.evaluation_seed", self.evaluation_seed, 0, SEED_RANGE - 1)
        self.action_values = action_values(self.actions, spec)
        self.components = observation_components(self.observation, spec)
        self.reward_low, self.reward_high = check_reward_bounds(self.reward_bounds)
        check_range(
            "task.success_reward", self.success_reward, self.reward_low, self.reward_high,
            low_open=True,
        )  # fmt: skip
        check_range("task.success_steps", self.success_steps, 1, None)
        limit = spec["step_limit"]
        if self.episode_steps is None:
            if limit is None:
                raise ConfigError(
                    f"task.episode_steps: {self.domain} {self.task} has no time limit; declare one"
                )
            self.episode_steps = limit
        elif limit is not None:
            check_range("task.episode_steps", self.episode_steps, 1, limit)
        super().__post_init__()

    @property
    def control_period(self) -> float:
        """Return the control step (s): the suite's control timestep."""
        return task_spec(self.domain, self.task)["control_timestep"]


@functools.lru_cache(maxsize=32)
def _spec(domain: str, task: str) -> dict:
    from dm_control import suite
    from dm_control.suite import base

    if domain not in suite.TASKS_BY_DOMAIN:
        raise ConfigError(
            f"task.domain={domain!r} is not a dm_control suite domain: one of "
            f"{sorted(suite.TASKS_BY_DOMAIN)}"
        )
    if task not in suite.TASKS_BY_DOMAIN[domain]:
        raise ConfigError(
            f"task.task={task!r} is not a task of the suite's {domain!r}: one of "
            f"{sorted(suite.TASKS_BY_DOMAIN[domain])}"
        )
    env = suite.load(domain, task, task_kwargs={"random": 0})
    action = env.action_spec()
    # The suite's Environment ends an episode after time_limit / control_timestep steps
    # (its _step_limit; infinite without a time limit), and earlier where the task's
    # get_termination says so; only lqr's overrides base.Task's (which never ends one).
    limit = env._step_limit
    return {
        "observation": {key: tuple(s.shape) for key, s in env.observation_spec().items()},
        "action_shape": tuple(action.shape),
        "action_low": np.broadcast_to(action.minimum, action.shape).astype(float),
        "action_high": np.broadcast_to(action.maximum, action.shape).astype(float),
        "step_limit": None if math.isinf(limit) else int(round(limit)),
        "control_timestep": float(env.control_timestep()),
        "terminates": type(env.task).get_termination is not base.Task.get_termination,
    }


def task_spec(domain: str, task: str) -> dict:
    """Return the observation shapes, action spec, step limit, control timestep and
    whether the task can terminate early, of the suite's ``domain`` ``task`` (loaded once
    per process); an unknown domain or task is a ConfigError naming the key."""
    return _spec(str(domain), str(task))


def action_values(actions, spec: dict) -> np.ndarray:
    """Return the declared discrete actions as an array [n, *shape], each checked against
    the action spec (its shape and bounds)."""
    shape, low, high = spec["action_shape"], spec["action_low"], spec["action_high"]
    if not actions:
        raise ConfigError(
            f"task.actions={actions!r}: declare the discrete values of the action spec "
            f"(shape {shape}, in [{low.tolist()}, {high.tolist()}]), e.g. "
            "task.actions=[-1.0,0.0,1.0] for a one-dimensional one"
        )
    values = []
    for k, action in enumerate(actions):
        where = f"task.actions[{k}]"
        try:
            value = np.asarray(action, dtype=float)
        except (ValueError, TypeError):
            raise ConfigError(f"{where}={action!r} is not a number or a list of numbers") from None
        if value.shape == () and shape == (1,):
            value = value.reshape(1)  # a number, for a one-dimensional spec
        if value.shape != shape:
            raise ConfigError(
                f"{where}={action!r} has shape {value.shape}: the action spec's is {shape}"
            )
        if not np.isfinite(value).all():
            raise ConfigError(f"{where}={action!r} holds a non-finite value")
        if ((value < low) | (value > high)).any():
            raise ConfigError(
                f"{where}={action!r} is outside the action spec's bounds [{low.tolist()}, "
                f"{high.tolist()}]"
            )
        values.append(value)
    values = np.stack(values)
    if len({v.tobytes() for v in values}) != len(values):
        raise ConfigError(f"task.actions={list(actions)!r} repeats a value")
    return values


def component_name(key: str, index: int | None) -> str:
    """Return a component's name as the docs and messages write it: ``key[index]``."""
    return str(key) if index is None else f"{key}[{index}]"


def observation_components(observation, spec: dict) -> list[dict]:
    """Return, per declared component in order, its observation key, the index into the
    key's flattened array, its bins and bounds, checked against the task's observations."""
    shapes = spec["observation"]
    if not observation:
        raise ConfigError(
            "task.observation is empty: declare at least one component, e.g. "
            "task.observation=[{key: velocity, bins: 6, low: -10.0, high: 10.0}] "
            f"(the task's observations: {observations_text(shapes)})"
        )
    if isinstance(observation, dict | str):
        raise ConfigError(
            "task.observation: give a list of components, each {key, index, bins, low, high}"
        )
    components, seen = [], set()
    for k, entry in enumerate(observation):
        where = f"task.observation[{k}]"
        try:
            entry = dict(entry)
        except (TypeError, ValueError):
            raise ConfigError(f"{where}={entry!r}: give {{key, index, bins, low, high}}") from None
        unknown = sorted(set(entry) - set(COMPONENT_KEYS))
        if unknown:
            raise ConfigError(f"{where}: unknown keys {unknown}; a component has {COMPONENT_KEYS}")
        component = observation_component(where, entry, shapes)
        entry_of = (component["key"], component["index"])
        if entry_of in seen:
            raise ConfigError(f"{where}: component {component['name']} is declared twice")
        seen.add(entry_of)
        components.append(component)
    n_states = math.prod(c["bins"] for c in components)
    check_range("task.observation (its states)", n_states, 1, MAX_STATES)
    return components


def observation_component(where: str, entry: dict, shapes: dict) -> dict:
    """Return one component (``observation_components``) from its declared ``entry``."""
    key = entry.get("key")
    if key not in shapes:
        raise ConfigError(
            f"{where}.key={key!r} is not an observation of the task: one of "
            f"{observations_text(shapes)}"
        )
    size = math.prod(shapes[key])
    index = entry.get("index")
    if index is None:
        if size != 1:
            raise ConfigError(
                f"{where}.index: observation {key!r} has {size} entries (shape "
                f"{shapes[key]}); declare which, an index in [0, {size - 1}]"
            )
        flat = 0
    else:
        if isinstance(index, bool) or not isinstance(index, int | np.integer):
            raise ConfigError(f"{where}.index={index!r} is not an integer")
        if not 0 <= index < size:
            raise ConfigError(
                f"{where}.index={index!r} is out of range: observation {key!r} has {size} "
                f"entries (shape {shapes[key]}), indices 0 .. {size - 1}"
            )
        flat = int(index)
    bins = entry.get("bins")
    if bins is None:
        raise ConfigError(f"{where}.bins: declare the number of bins")
    if isinstance(bins, bool) or not isinstance(bins, int | np.integer):
        raise ConfigError(f"{where}.bins={bins!r} is not an integer")
    check_range(f"{where}.bins", bins, 2, MAX_BINS)
    bounds = []
    for side in ("low", "high"):
        value = entry.get(side)
        if value is None:
            raise ConfigError(
                f"{where}.{side}: declare the bound (the suite's observations have none)"
            )
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ConfigError(f"{where}.{side}={value!r} is not a number") from None
        if not math.isfinite(value):
            raise ConfigError(f"{where}.{side}={value!r} must be finite")
        bounds.append(value)
    low, high = bounds
    if low >= high:
        raise ConfigError(f"{where}.low={low!r} must be below {where}.high={high!r}")
    return {
        "name": component_name(key, None if index is None else flat),
        "key": key,
        # the entry of the key's array (() for a scalar observation), and its flat index
        "index": tuple(int(i) for i in np.unravel_index(flat, shapes[key])),
        "flat": flat,
        "bins": int(bins),
        "low": low,
        "high": high,
    }


def observations_text(shapes: dict) -> str:
    """Return the task's observations as ``key (entries)`` for a message."""
    return ", ".join(f"{key} ({math.prod(shape)})" for key, shape in shapes.items())


SCHEMAS = {"task": {"dm_suite": DmSuiteTaskConfig}}
