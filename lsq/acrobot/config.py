"""The acrobot task's parameters: one dataclass, usable as a Hydra structured config.

The physics and the reward are dm_control's (``dm_control.suite.acrobot``); this config
chooses only what the suite leaves open: the suite task (its reward), the discrete
torques, the tabular state, the protocol and what counts as a success.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lsq.protocol import HeldGoalProtocol
from lsq.validation import check_actions, check_choice, check_range

# dm_control.suite.acrobot's tasks: swingup (dense tolerance of the tip to the target),
# swingup_sparse (1 inside the target, 0 outside).
SUITE_TASKS = ("swingup", "swingup_sparse")
INITIAL_STATES = ("hanging", "random")  # hanging still (paper), or the suite's uniform start
# The suite's control step: its Environment gets no control_timestep, so one control step
# is one physics step, the MJCF's timestep of 0.01 s (tests/test_acrobot_engine.py checks
# both against dm_control).
SUITE_CONTROL_TIMESTEP = 0.01


@dataclass
class AcrobotTaskConfig(
    HeldGoalProtocol,
    # Success: the tip inside the suite's target sphere for this long without a break (s):
    # 3 control steps, not one grazing sample; the pumping controller's passes through the
    # top from hanging last 4 steps, and nothing here balances (docs/acrobot.md).
    success_time=0.03,
    # The stagnant-loop detector (lsq.metrics): its window and longest period, in
    # control steps (6 s and 3 s: the acrobot swings with a period of about 2-3 s).
    loop_window=600,
    loop_max_period=300,
    # Protocol (lsq.protocol, as the giant swing's): control steps per episode (the
    # suite's 10 s); episodes, random episodes and greedy evaluations by default.
    episode_steps=1000,
):
    """Suite task, discrete torques, discretisation, protocol and success of the acrobot."""

    name: str = "acrobot"
    suite_task: str = "swingup"
    # Discrete actions: elbow controls in the actuator's ctrlrange [-1, 1] (gear 2: N m x 2).
    torques: list[float] = field(default_factory=lambda: [-1.0, 0.0, 1.0])
    # Tabular state: uniform bins of the shoulder and the elbow angle (each wrapped onto
    # [-pi, pi), 0 hanging straight down) x the signs of the two angular velocities.
    shoulder_bins: int = 12
    elbow_bins: int = 12
    velocity_sign: bool = True
    # Start of every episode: hanging still, or the suite's uniform random angles.
    initial_state: str = "hanging"

    def __post_init__(self) -> None:
        check_choice("task.suite_task", self.suite_task, SUITE_TASKS)
        check_actions("task.torques", self.torques, "elbow control", -1.0, 1.0)
        check_range("task.shoulder_bins", self.shoulder_bins, 2, 360)
        check_range("task.elbow_bins", self.elbow_bins, 2, 360)
        check_choice("task.initial_state", self.initial_state, INITIAL_STATES)
        super().__post_init__()  # success_time, the loop detector, the protocol

    @property
    def control_period(self) -> float:
        """Return the control step (s): the suite's, one physics step."""
        return SUITE_CONTROL_TIMESTEP


SCHEMAS = {"task": {"acrobot": AcrobotTaskConfig}}
