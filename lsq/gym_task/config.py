"""A gymnasium task's parameters: one dataclass, usable as a Hydra structured config.

Gymnasium fixes the environment (``task.id``: its dynamics, reward, ``terminated``,
start and, through its ``TimeLimit``, the step limit ``max_episode_steps``).  This config
declares what the tabular agents need and gymnasium does not say: the discrete actions
of a continuous (``Box``) action space, the tabular state (bins of chosen observation
variables over bounds: the observation space's where finite, declared where not), the
reward bounds, what counts as success, and the protocol.  Everything is checked against
the environment's own spaces when the config becomes an object, before any job runs;
each error names the key.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lsq.protocol import LoopDetectorProtocol
from lsq.validation import ConfigError, check_choice, check_range, check_reward_bounds

MAX_BINS = 360  # per observation variable (a bound on the table, not a physical one)
MAX_STATES = 10_000_000  # the table's rows (Q is [trials, states, actions] in memory)
# What counts as a success: the environment's ``terminated`` (a goal, e.g. MountainCar's
# flag), or the episode running to its step limit without terminating (a balance task,
# e.g. CartPole, whose ``terminated`` is the pole falling).
SUCCESS = ("terminated", "time_limit")
# How the trials are vectorised: SyncVectorEnv, one gymnasium.make env per trial ("auto",
# "sync"); or CartPole-v1's native CartPoleVectorEnv stepped by hand ("vector_entry_point";
# lsq.gym_task.engine says why no native vector env is taken as it is).
VECTORIZATION = ("auto", "sync", "vector_entry_point")


@dataclass
class ObservationVariable:
    """The bins of one observation variable: ``bins`` uniform bins of [low, high] (each
    bound the observation space's where finite; values outside fall in the end bins), or
    declared interior ``edges`` (strictly increasing; len(edges) + 1 bins)."""

    bins: int | None = None
    low: float | None = None
    high: float | None = None
    edges: list[float] | None = None


@dataclass
class GymTaskConfig(
    LoopDetectorProtocol,
    # The stagnant-loop detector (lsq.metrics): its window and longest period, in steps.
    loop_window=100,
    loop_max_period=50,
    # The step limit (None: the environment's max_episode_steps, its TimeLimit).
    episode_steps=None,
):
    """A registered gymnasium environment, its declared actions, state, rewards, success."""

    name: str = "gymnasium"
    # The environment: gymnasium.make(id); any registered id.
    id: str = "CartPole-v1"
    # Discrete values of a Box action space (each a number, or a list of the space's
    # shape); must be unset for a Discrete space (its actions are the agent's).
    actions: list[Any] | None = None
    # Names of the observation's entries, in order (ours: gymnasium's spaces name none),
    # so that ``observation`` may name them; empty: only indices.
    names: list[str] = field(default_factory=list)
    # The tabular state: variable (index or name) -> its bins; the state is their
    # mixed-radix index, the first variable the most significant.
    # (values: ObservationVariable's keys; untyped, so that one override can set the
    # whole mapping: task.observation="{0: {bins: 6}, 2: {edges: [-0.1, 0.1]}}")
    observation: Any = None
    # The bounds [low, high] of one step's reward (LS-Q and UCB-Q normalise Q by them).
    reward_bounds: list[float] | None = None
    success: str = "terminated"
    # The observation variable the episode metrics read as an angle (None: none, 0).
    angle: str | None = None
    # The seed of the greedy evaluations' reset (every evaluation from the same start, on
    # a stream of its own: the trial's is kept aside).
    evaluation_seed: int = 0
    vectorization: str = "auto"

    def __post_init__(self) -> None:
        spaces = environment_spaces(self.id)
        check_choice("task.success", self.success, SUCCESS)
        check_choice("task.vectorization", self.vectorization, VECTORIZATION)
        check_range("task.evaluation_seed", self.evaluation_seed, 0)
        self.action_values = action_values(self.actions, spaces["action"])
        self.variables = observation_variables(self, spaces["observation"])
        self.reward_low, self.reward_high = check_reward_bounds(self.reward_bounds)
        if self.angle is not None:
            self.angle_index = variable_index("task.angle", self.angle, self.names, spaces)
        else:
            self.angle_index = None
        limit = spaces["max_episode_steps"]
        if self.episode_steps is None:
            if limit is None:
                raise ConfigError(
                    f"task.episode_steps: {self.id} has no max_episode_steps; declare one"
                )
            self.episode_steps = limit
        elif limit is not None:
            check_range("task.episode_steps", self.episode_steps, 1, limit)
        super().__post_init__()  # the loop detector, the protocol

    @property
    def control_period(self) -> float:
        """Return the control step in the metrics' units: one environment step."""
        return 1.0

    @property
    def success_steps(self) -> int:
        """Return the steps in the success condition that make a success: one."""
        return 1


@functools.lru_cache(maxsize=32)
def _spaces(env_id: str) -> dict:
    import gymnasium

    try:
        spec = gymnasium.spec(env_id)
    except gymnasium.error.Error as error:
        raise ConfigError(
            f"task.id={env_id!r} is not a registered gymnasium environment ({error})"
        ) from None
    env = gymnasium.make(env_id)
    try:
        return {
            "observation": env.observation_space,
            "action": env.action_space,
            "max_episode_steps": spec.max_episode_steps,
        }
    finally:
        env.close()


def environment_spaces(env_id: str) -> dict:
    """Return the observation and action spaces and max_episode_steps of ``env_id``
    (made once per process); an unknown id is a ConfigError naming ``task.id``."""
    return _spaces(str(env_id))


def action_values(actions, space) -> np.ndarray | None:
    """Return the declared discrete values of a Box ``space`` as an array [n, *shape]
    (None for a Discrete space: its own actions)."""
    from gymnasium import spaces

    if isinstance(space, spaces.Discrete):
        if actions is not None:
            raise ConfigError(
                f"task.actions is for a continuous (Box) action space; this one is {space}"
            )
        return None
    if not isinstance(space, spaces.Box):
        raise ConfigError(f"task.id: the action space {space} is neither Discrete nor Box")
    if not actions:
        raise ConfigError(
            f"task.actions: the action space {space} is continuous; declare its discrete "
            "values (e.g. task.actions=[-1.0,0.0,1.0])"
        )
    try:
        values = np.array([np.broadcast_to(a, space.shape) for a in actions], dtype=float)
    except (ValueError, TypeError):
        raise ConfigError(
            f"task.actions={list(actions)!r}: each value must be a number or a list of "
            f"shape {space.shape}"
        ) from None
    if not np.isfinite(values).all():
        raise ConfigError(f"task.actions={list(actions)!r} holds a non-finite value")
    if ((values < space.low) | (values > space.high)).any():
        raise ConfigError(
            f"task.actions={list(actions)!r} is outside the action space [{space.low}, "
            f"{space.high}]"
        )
    if len({v.tobytes() for v in values}) != len(values):
        raise ConfigError(f"task.actions={list(actions)!r} repeats a value")
    return values.astype(space.dtype)


def variable_index(key: str, variable, names, spaces: dict) -> int:
    """Return the observation index of ``variable`` (an index or one of ``names``)."""
    size = int(np.prod(spaces["observation"].shape))
    text = str(variable)
    if text in names:
        return list(names).index(text)
    if text.lstrip("-").isdigit() and 0 <= int(text) < size:
        return int(text)
    raise ConfigError(
        f"{key}={variable!r} is not an observation variable: give an index in [0, "
        f"{size - 1}] or one of task.names {list(names)}"
    )


def observation_variables(task: GymTaskConfig, space) -> list[dict]:
    """Return, per declared variable in order, its index and bins (``edges``: the
    interior edges; or ``low``, ``high`` and ``bins``), checked against the Box ``space``."""
    from gymnasium import spaces

    if not isinstance(space, spaces.Box) or len(space.shape) != 1:
        raise ConfigError(f"task.id: the observation space {space} is not a 1-D Box")
    names = list(task.names)
    if len(names) > space.shape[0] or len(set(names)) != len(names):
        raise ConfigError(
            f"task.names={names!r}: at most {space.shape[0]} distinct names, one per entry"
        )
    if not task.observation:
        raise ConfigError("task.observation is empty: declare at least one variable's bins")
    variables, seen = [], set()
    for key, spec in task.observation.items():
        where = f"task.observation.{key}"
        index = variable_index(where, key, names, {"observation": space})
        if index in seen:
            raise ConfigError(f"{where}: variable {index} is declared twice")
        seen.add(index)
        variables.append(variable_bins(where, index, spec, space))
    n_states = math.prod(v["bins"] for v in variables)
    check_range("task.observation (its states)", n_states, 1, MAX_STATES)
    return variables


def variable_bins(where: str, index: int, spec, space) -> dict:
    """Return one variable's index and bins (see ``observation_variables``)."""
    if not isinstance(spec, ObservationVariable):
        try:
            spec = ObservationVariable(**dict(spec))
        except TypeError:
            raise ConfigError(f"{where}={spec!r}: give {{bins, low, high}} or {{edges}}") from None
    if spec.edges is not None:
        if spec.bins is not None or spec.low is not None or spec.high is not None:
            raise ConfigError(f"{where}: give either edges or bins (with low, high), not both")
        edges = np.asarray(spec.edges, dtype=float)
        if edges.size < 1 or not np.isfinite(edges).all() or (np.diff(edges) <= 0).any():
            raise ConfigError(
                f"{where}.edges={list(spec.edges)!r}: need finite, strictly increasing edges"
            )
        check_range(f"{where}.edges (its bins)", edges.size + 1, 2, MAX_BINS)
        return {"index": index, "bins": edges.size + 1, "edges": edges}
    if spec.bins is None:
        raise ConfigError(f"{where}.bins: declare the bins (or edges)")
    check_range(f"{where}.bins", spec.bins, 2, MAX_BINS)
    bounds = []
    for side, declared, own in (
        ("low", spec.low, float(space.low[index])),
        ("high", spec.high, float(space.high[index])),
    ):
        value = own if declared is None else float(declared)
        if not math.isfinite(value):
            raise ConfigError(
                f"{where}.{side}: the observation space's bound is {own}; declare a finite one"
            )
        bounds.append(value)
    low, high = bounds
    if low >= high:
        raise ConfigError(f"{where}.low={low!r} must be below {where}.high={high!r}")
    return {"index": index, "bins": int(spec.bins), "low": low, "high": high}


SCHEMAS = {"task": {"gymnasium": GymTaskConfig}}
