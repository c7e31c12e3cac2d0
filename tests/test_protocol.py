"""The protocol's config bases (lsq.protocol): their fields come after a task's own, with
the defaults the task gives, and are checked with errors that name the key."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import pytest
from omegaconf import OmegaConf

from lsq.protocol import EpisodeProtocol, HeldGoalProtocol, LoopDetectorProtocol
from lsq.validation import ConfigError


@dataclass
class Walk(LoopDetectorProtocol, loop_window=40, loop_max_period=20, episode_steps=None):
    name: str = "walk"
    cells: int = 5

    def __post_init__(self) -> None:
        if self.episode_steps is None:
            self.episode_steps = 10 * self.cells
        super().__post_init__()


@dataclass
class Reach(
    HeldGoalProtocol, success_time=0.3, loop_window=40, loop_max_period=20, episode_steps=9
):
    name: str = "reach"
    control_period: float = 0.1


def test_the_protocol_fields_follow_the_tasks_own_with_its_defaults():
    fields = {f.name: f for f in dataclasses.fields(Walk)}
    assert list(fields) == [
        "name", "cells", "loop_window", "loop_max_period", "episode_steps", "episodes",
        "random_episodes", "greedy_evaluations",
    ]  # fmt: skip
    defaults = [fields[k].default for k in ("loop_window", "loop_max_period", "episodes")]
    assert defaults == [40, 20, 100]
    assert fields["episode_steps"].type == "int | None"  # a default of None: optional
    assert Walk().episode_steps == 50
    assert list(OmegaConf.structured(Walk)) == list(fields)
    assert [f.name for f in dataclasses.fields(Reach)][2] == "success_time"
    assert Reach().success_steps == 3 and Reach(success_time=0.01).success_steps == 1


@pytest.mark.parametrize(
    ("cls", "overrides", "key"),
    [
        (Walk, {"loop_window": 1}, "task.loop_window=1"),
        (Walk, {"loop_max_period": 21}, "task.loop_max_period=21"),
        (Walk, {"episodes": 0}, "task.episodes=0"),
        (Walk, {"greedy_evaluations": 101}, "task.greedy_evaluations=101"),
        (Reach, {"success_time": 0.0}, "task.success_time=0.0"),
    ],
)
def test_a_bad_protocol_value_names_its_key(cls, overrides, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        cls(**overrides)


def test_a_subclass_gives_the_domain_defaults_as_class_keywords():
    with pytest.raises(TypeError, match="no default for episode_steps"):

        class NoLimit(EpisodeProtocol):
            pass

    with pytest.raises(TypeError, match=r"declares the protocol fields \['episodes'\]"):

        class Redeclared(EpisodeProtocol, episode_steps=5):
            episodes: int = 3

    with pytest.raises(TypeError, match="not among its protocol fields"):

        class Unknown(EpisodeProtocol, episode_steps=5, loop_window=3):
            pass


def test_a_subclass_of_a_task_config_keeps_its_fields_and_may_change_a_default():
    @dataclass
    class LongerWalk(Walk, episodes=7):
        extra: int = 1

    names = [f.name for f in dataclasses.fields(LongerWalk)]
    assert names == [f.name for f in dataclasses.fields(Walk)] + ["extra"]
    assert LongerWalk().episodes == 7 and LongerWalk().loop_window == 40
