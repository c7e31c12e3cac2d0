"""The giant-swing task's parameters: one dataclass, usable as a Hydra structured config.

Defaults are docs/giant_swing.md's measured starting point (a compact gymnast robot of about
0.4 m and 1 kg with hobby-servo joints); docs/giant_swing.md gives the sources and the
calibration that confirmed them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lsq.protocol import EpisodeProtocol
from lsq.validation import ConfigError, check_choice, check_range

REWARDS = ("height", "rotation")
STATE_ANGLES = ("hands", "toe")
INTEGRATORS = ("implicitfast", "RK4", "implicit", "Euler")  # MuJoCo's option/integrator
MAX_TIMESTEP = 0.05  # s: the largest physics step of the timestep studies (docs/giant_swing.md)


@dataclass
class GiantSwingTaskConfig(
    EpisodeProtocol,
    # Protocol (lsq.protocol): control steps per episode; episodes, leading random
    # episodes and greedy evaluation episodes by default.
    episode_steps=1000,
):
    """Model, servo, action, reward, discretisation and protocol of the giant-swing task."""

    name: str = "giant_swing"
    # Links (arms / torso / legs): lengths in m, masses in kg.
    arm_length: float = 0.12
    torso_length: float = 0.13
    leg_length: float = 0.15
    arm_mass: float = 0.15
    torso_mass: float = 0.5
    leg_mass: float = 0.35
    # Passive hinge of the hands on the bar, and the two servoed joints (N m s / rad):
    # docs/giant_swing.md's 0.001 / 0, the calibration search's pick with 0.8 N m servos.  (They
    # were raised to 0.002 / 0.005 against random actions that spun round; that came from
    # implicitfast's numerical energy at 5 ms; giant_swing_hard keeps them.)
    bar_damping: float = 0.001
    joint_damping: float = 0.0
    # Position servos: gain kp (N m / rad), velocity gain kv (N m s / rad), torque limit (N m).
    servo_kp: float = 2.0
    servo_kv: float = 0.05
    # 1.3 N m (0.4 before issue 12, 0.8 in its second pass, 1.2 in its third): the fifth
    # pass of the calibration search, the candidate closest to the old domain whose own
    # equal-tuning pick learns the giant swing (criterion 5 on 100 trials; 1.2 N m: 0.53)
    # (docs/giant_swing.md, calibration search, fifth pass).
    servo_torque_limit: float = 1.3
    # Physics step (s), MuJoCo integrator and control period (s); the control period is a
    # whole number of steps.  RK4 at 12.5 ms, 4 substeps of the 0.05-s control period (the
    # calibration search's third pass: at 0.1 s the robot turns once in about 5 decisions
    # once it rotates): the third timestep study's largest step with no significant
    # difference from RK4 at 2.5 ms (25 ms diverges); implicitfast at 5 ms (docs/giant_swing.md's)
    # is not converged, and diverges on this robot (docs/giant_swing.md, timestep study).
    timestep: float = 0.0125
    integrator: str = "RK4"
    control_period: float = 0.05
    # Discrete actions: every (shoulder, hip) pair of these servo targets (degrees).
    shoulder_targets_deg: list[float] = field(default_factory=lambda: [-60.0, 0.0, 60.0])
    hip_targets_deg: list[float] = field(default_factory=lambda: [-90.0, 0.0, 45.0])
    reward: str = "height"
    # Tabular state: bar-angle bins x sign of its velocity x (optionally) current posture.
    # ``state_angle``: the angle those bins and that sign are of: ``hands`` (the hands' hinge
    # on the bar) or ``toe`` (the bar-to-toe line: the whole body's swing phase).
    state_angle: str = "toe"
    bar_angle_bins: int = 12
    velocity_sign: bool = True
    # Classes of the bar's speed |velocity| (rad/s edges, increasing; empty: none): the
    # "dynamic information" Hara et al. (2011) embed in the giant-swing robot's state.
    bar_speed_edges: list[float] = field(default_factory=list)
    # The posture is left out by default (third pass of the search: 9 x fewer states).
    include_posture: bool = False

    def __post_init__(self) -> None:
        for key in ("arm_length", "torso_length", "leg_length"):
            check_range(f"task.{key}", getattr(self, key), 0.0, 10.0, low_open=True)
        for key in ("arm_mass", "torso_mass", "leg_mass"):
            check_range(f"task.{key}", getattr(self, key), 0.0, 100.0, low_open=True)
        check_range("task.bar_damping", self.bar_damping, 0.0, 10.0)
        check_range("task.joint_damping", self.joint_damping, 0.0, 10.0)
        check_range("task.servo_kp", self.servo_kp, 0.0, 1000.0, low_open=True)
        check_range("task.servo_kv", self.servo_kv, 0.0, 100.0)
        check_range("task.servo_torque_limit", self.servo_torque_limit, 0.0, 100.0, low_open=True)
        check_range("task.timestep", self.timestep, 0.0, MAX_TIMESTEP, low_open=True)
        check_choice("task.integrator", self.integrator, INTEGRATORS)
        check_range("task.control_period", self.control_period, self.timestep, 10.0)
        ratio = self.control_period / self.timestep
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ConfigError(
                f"task.control_period={self.control_period!r} is not a whole number of "
                f"task.timestep={self.timestep!r}"
            )
        for key in ("shoulder_targets_deg", "hip_targets_deg"):
            values = list(getattr(self, key))
            check_range(f"task.{key} length", len(values), 1, None)
            for value in values:
                check_range(f"task.{key}", value, -180.0, 180.0)
        check_choice("task.reward", self.reward, REWARDS)
        check_choice("task.state_angle", self.state_angle, STATE_ANGLES)
        check_range("task.bar_angle_bins", self.bar_angle_bins, 1, 360)
        edges = list(self.bar_speed_edges)
        for value in edges:
            check_range("task.bar_speed_edges", value, 0.0, 1000.0, low_open=True)
        if any(b <= a for a, b in zip(edges, edges[1:], strict=False)):
            raise ConfigError(f"task.bar_speed_edges={edges!r} must be strictly increasing")
        super().__post_init__()  # the protocol

    @property
    def substeps(self) -> int:
        """Return the number of physics steps per control period."""
        return round(self.control_period / self.timestep)

    @property
    def body_length(self) -> float:
        """Return the distance from the bar to the toes when the body is straight (m)."""
        return self.arm_length + self.torso_length + self.leg_length


SCHEMAS = {"task": {"giant_swing": GiantSwingTaskConfig}}
