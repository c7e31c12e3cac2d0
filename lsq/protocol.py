"""The learning protocol every lockstep task shares (``lsq.td.learn``): its config fields,
their checks and which episodes a greedy evaluation follows.

Every domain's task config is a dataclass that extends one of the bases here, so that
the fields the protocol reads are declared, defaulted and checked once and no domain
imports another for them:

- ``EpisodeProtocol``: control steps per episode (``episode_steps``: the episode's
  length, or its step limit where episodes end early), episodes per trial
  (``episodes``: 100), leading episodes of uniformly random actions
  (``random_episodes``: 1) and greedy evaluation episodes (``greedy_evaluations``: the
  agent's policy with its exploration off and its learning frozen, evenly spaced, the
  last after the last episode; 0, the default: none);
- ``LoopDetectorProtocol``: and, before those, the stagnant-loop detector's window and
  longest period (``loop_window``, ``loop_max_period``: control steps, ``lsq.metrics``);
- ``HeldGoalProtocol``: and, before those, the time the goal must be held without a
  break to count as a success (``success_time``, s; ``success_steps`` is it in control
  steps, at least one, by the subclass's ``control_period``).

The fields come after the task's own, in the order above, so that a config, its
resolved YAML and the report's parameter tables list the task's own parameters first:
``__init_subclass__`` appends them to the subclass before ``@dataclass`` reads it.  What
depends on the domain has no default here and is given as a class keyword, with the
domain's reasons beside it::

    @dataclass
    class MyTaskConfig(LoopDetectorProtocol, loop_window=100, loop_max_period=50,
                       episode_steps=500):
        name: str = "my_task"
        ...

        def __post_init__(self) -> None:
            ...  # the task's own checks, then the protocol's:
            super().__post_init__()

A class keyword of None makes the field optional (``int | None``).  Each check raises
``ConfigError`` naming its key (``task.loop_window``, ...), as ``lsq.validation`` words it.
"""

from __future__ import annotations

from dataclasses import MISSING
from typing import Any, ClassVar

from lsq.validation import check_episode_protocol, check_loop_detector, check_range


def evaluated_after(task, episode: int) -> bool:
    """Return whether a greedy evaluation follows ``episode`` (0-based) of ``task``: after
    episodes ceil(k E / n) - 1 for k = 1 .. n (E = ``task.episodes``, n =
    ``task.greedy_evaluations``)."""
    n, total = task.greedy_evaluations, task.episodes
    return (episode + 1) * n // total > episode * n // total


class EpisodeProtocol:
    """Base of a lockstep task's config dataclass: the protocol's fields (module
    docstring), their checks and its methods."""

    # (name, type, default) of the fields appended to a subclass, in order; MISSING: the
    # subclass gives the default as a class keyword.
    FIELDS: ClassVar[tuple[tuple[str, str, Any], ...]] = (
        ("episode_steps", "int", MISSING),
        ("episodes", "int", 100),
        ("random_episodes", "int", 1),
        ("greedy_evaluations", "int", 0),
    )

    def __init_subclass__(cls, **defaults: Any) -> None:
        super().__init_subclass__()
        if "FIELDS" in cls.__dict__:  # a base that declares more fields holds none itself
            if defaults:
                raise TypeError(f"{cls.__name__} declares FIELDS; it takes no defaults")
            return
        names = [name for name, _, _ in cls.FIELDS]
        unknown = sorted(set(defaults) - set(names))
        if unknown:
            raise TypeError(f"{cls.__name__}: {unknown} are not among its protocol fields {names}")
        own = dict(cls.__dict__.get("__annotations__", {}))
        declared = [name for name in names if name in own]
        if declared:
            raise TypeError(
                f"{cls.__name__} declares the protocol fields {declared}: give their defaults "
                "as class keywords"
            )
        inherited = getattr(cls, "__dataclass_fields__", {})
        for name, kind, default in cls.FIELDS:
            if name in inherited and name not in defaults:
                continue  # a dataclass base holds it already
            value = defaults.get(name, default)
            if value is MISSING:
                raise TypeError(f"{cls.__name__} gives no default for {name} (class keyword)")
            own[name] = f"{kind} | None" if value is None else kind
            setattr(cls, name, value)
        cls.__annotations__ = own

    def __post_init__(self) -> None:
        check_episode_protocol(self)

    def evaluated_after(self, episode: int) -> bool:
        """Return whether a greedy evaluation follows ``episode`` (:func:`evaluated_after`)."""
        return evaluated_after(self, episode)


class LoopDetectorProtocol(EpisodeProtocol):
    """The protocol with the stagnant-loop detector's options (module docstring)."""

    FIELDS = (
        ("loop_window", "int", MISSING),
        ("loop_max_period", "int", MISSING),
        *EpisodeProtocol.FIELDS,
    )

    def __post_init__(self) -> None:
        check_loop_detector(self)
        super().__post_init__()


class HeldGoalProtocol(LoopDetectorProtocol):
    """The loop detector's protocol with a success that holds the goal for
    ``success_time`` (module docstring); the subclass gives ``control_period``."""

    FIELDS = (("success_time", "float", MISSING), *LoopDetectorProtocol.FIELDS)
    control_period: float

    def __post_init__(self) -> None:
        check_range("task.success_time", self.success_time, 0.0, 1000.0, low_open=True)
        super().__post_init__()

    @property
    def success_steps(self) -> int:
        """Return ``success_time`` in control steps (at least one)."""
        return max(1, round(self.success_time / self.control_period))
