"""The cartpole task's parameters: one dataclass, usable as a Hydra structured config.

The physics, the swing-up start and the reward are dm_control's
(``dm_control.suite.cartpole``, task ``swingup``); this config chooses only what the suite
leaves open: the discrete forces, the tabular state, the start (the suite's random one or
its mean), the protocol and what counts as a success.  The constants below are the
installed suite's (``tests/test_cartpole_engine.py`` checks each against dm_control).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lsq.protocol import HeldGoalProtocol
from lsq.validation import check_actions, check_choice, check_range

# The slide motor's ctrlrange in cartpole.xml (gear 10: a control of 1 is a 10-N force).
CTRL_RANGE = (-1.0, 1.0)
# The slider joint's range in cartpole.xml (m): the rail's end stops (a soft limit, the
# cart can press slightly past it).  The cart-position bins span it.
SLIDER_RANGE = (-1.8, 1.8)
# The suite's control step: its Environment gets no control_timestep, so one control step
# is one physics step, the MJCF's timestep of 0.01 s; its episode is 10 s, 1000 steps.
SUITE_CONTROL_TIMESTEP = 0.01
# suite: the suite's swing-up start (Balance.initialize_episode, swing_up=True), drawn
# per trial; hanging: its mean (hanging still, cart centred), drawing nothing.
INITIAL_STATES = ("suite", "hanging")


@dataclass
class CartpoleTaskConfig(
    HeldGoalProtocol,
    # Success: inside the suite's sparse swing-up goal (|x| <= 0.25 m, cos >= 0.995) for this
    # long without a break (s): one control step, i.e. entering the goal, which a pole
    # swinging through the top passes in a few steps (docs/cartpole.md).
    success_time=0.01,
    # The stagnant-loop detector (lsq.metrics): its window and longest period, in
    # control steps (6 s and 3 s: the hanging pole's period is about 1.6 s).
    loop_window=600,
    loop_max_period=300,
    # Protocol (lsq.protocol, as the giant swing's): control steps per episode (the
    # suite's 10 s); episodes, random episodes and greedy evaluations by default.
    episode_steps=1000,
):
    """Discrete forces, discretisation, start, protocol and success of the cartpole."""

    name: str = "cartpole"
    # Discrete actions: slide-motor controls in the actuator's ctrlrange [-1, 1] (x gear 10 N).
    forces: list[float] = field(default_factory=lambda: [-1.0, 0.0, 1.0])
    # Tabular state: uniform bins of the pole angle from hanging (wrapped onto [-pi, pi))
    # x uniform bins of the cart position over the rail [-1.8, 1.8] m (outer bins take the
    # overshoot past the stops) x the signs of the cart's and the pole's velocities.
    angle_bins: int = 12
    position_bins: int = 5
    velocity_sign: bool = True
    # Start of every learning episode: the suite's swing-up start (N(0, 0.01^2) cart and
    # pole offsets from hanging, centred, and velocities), or its mean (hanging still).
    initial_state: str = "suite"

    def __post_init__(self) -> None:
        check_actions("task.forces", self.forces, "slide-motor control", *CTRL_RANGE)
        check_range("task.angle_bins", self.angle_bins, 2, 360)
        check_range("task.position_bins", self.position_bins, 2, 360)
        check_choice("task.initial_state", self.initial_state, INITIAL_STATES)
        super().__post_init__()  # success_time, the loop detector, the protocol

    @property
    def control_period(self) -> float:
        """Return the control step (s): the suite's, one physics step."""
        return SUITE_CONTROL_TIMESTEP


SCHEMAS = {"task": {"cartpole": CartpoleTaskConfig}}
