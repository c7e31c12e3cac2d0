"""Acrobot-v1's parameters: one dataclass, usable as a Hydra structured config.

Gymnasium fixes the physics (``lsq.acrobot_v1.dynamics``), the reward (-1 per step, 0 on
the step that reaches the goal), the goal, the start (uniform on [-0.1, 0.1]^4) and the
episode's limit (``TimeLimit``: 500 steps).  This config chooses the discrete torques
(gymnasium's three by default), the tabular state, the protocol and the loop detector.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from lsq.protocol import LoopDetectorProtocol
from lsq.validation import check_actions, check_range

# gymnasium's AcrobotEnv.dt: one control step is one RK4 step over [0, dt].
CONTROL_PERIOD = 0.2
# gymnasium.envs.registration: Acrobot-v1's max_episode_steps (the TimeLimit wrapper).
GYMNASIUM_EPISODE_STEPS = 500
MAX_BINS = 360  # per state variable (a bound on the table, not a physical one)


@dataclass
class AcrobotV1TaskConfig(
    LoopDetectorProtocol,
    # The stagnant-loop detector (lsq.metrics), in control steps of 0.2 s: a 20-s
    # window and periods up to 10 s (the hanging acrobot's normal modes take 3.3 s and
    # 2.2 s, 17 and 11 steps; pumped swings near the top are slower, docs/acrobot_v1.md).
    loop_window=100,
    loop_max_period=50,
    # Protocol (lsq.protocol): the step limit of an episode (gymnasium's TimeLimit; an
    # episode also ends at the goal); episodes, random episodes and greedy evaluations by
    # default.
    episode_steps=GYMNASIUM_EPISODE_STEPS,
):
    """Torques, discretisation, protocol and loop detector of gymnasium's Acrobot-v1."""

    # The fields that change the tabular state only: configs that differ in nothing else
    # share the physics, so their trials can run in one engine (``lsq.td.learn``).
    state_fields: ClassVar[tuple[str, ...]] = (
        "theta1_bins", "theta2_bins", "dtheta1_bins", "dtheta2_bins",
    )  # fmt: skip
    name: str = "acrobot_v1"
    # Discrete actions: the elbow torque of each (N m); gymnasium's AVAIL_TORQUE.
    torques: list[float] = field(default_factory=lambda: [-1.0, 0.0, 1.0])
    # Tabular state: uniform bins of each state variable over its full range (angles
    # [-pi, pi), velocities [-4 pi, 4 pi] and [-9 pi, 9 pi]): one tiling of the 6 x 6 x 6
    # x 6 grid of Sutton (1996)'s tile coding (docs/acrobot_v1.md).
    theta1_bins: int = 6
    theta2_bins: int = 6
    dtheta1_bins: int = 6
    dtheta2_bins: int = 6

    def __post_init__(self) -> None:
        check_actions("task.torques", self.torques, "elbow torque")
        for key in ("theta1_bins", "theta2_bins", "dtheta1_bins", "dtheta2_bins"):
            check_range(f"task.{key}", getattr(self, key), 2, MAX_BINS)
        super().__post_init__()  # the loop detector, the protocol

    @property
    def control_period(self) -> float:
        """Return the control step (s): gymnasium's dt."""
        return CONTROL_PERIOD

    @property
    def success_steps(self) -> int:
        """Return the steps at the goal that make a success: one (reaching it ends the
        episode)."""
        return 1


SCHEMAS = {"task": {"acrobot_v1": AcrobotV1TaskConfig}}
