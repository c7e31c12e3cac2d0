"""Giant-swing domain: a gymnast robot that must pump energy to rotate round a bar.

Written the way dm_control's suite domains are (see ``dm_control/suite/acrobot.py``):
the MJCF holds the physics, ``Physics`` answers named questions about it, ``GiantSwing``
is the task, and ``load`` returns a ``dm_control.rl.control.Environment``.

Angles: the bar angle is the hands' hinge angle, 0 when hanging straight down and growing
in the forward direction; MuJoCo keeps it unwrapped (a hinge without limits).
"""

from __future__ import annotations

import collections
import itertools
from importlib import resources

import numpy as np
from dm_control import mujoco
from dm_control.rl import control
from dm_control.suite import base, common

from lsq.swing import discretise
from lsq.swing.config import GiantSwingTaskConfig

BAR_HEIGHT = 0.6  # m above the (visual) floor; more than the robot's 0.4 m.
ROTATION_SPEED = 4 * np.pi  # rad/s of forward bar rotation that earns the full `rotation` reward.
JOINTS = ("hands", "shoulder", "hip")
SERVOS = ("shoulder", "hip")


def get_model_and_assets(cfg: GiantSwingTaskConfig | None = None) -> tuple[str, dict]:
    """Return the model XML string filled in from ``cfg`` and a dict of assets."""
    cfg = cfg or GiantSwingTaskConfig()
    template = resources.files("lsq.swing").joinpath("giant_swing.xml").read_text()
    xml = template.format(
        timestep=float(cfg.timestep),
        integrator=cfg.integrator,
        bar_damping=float(cfg.bar_damping),
        joint_damping=float(cfg.joint_damping),
        bar_height=BAR_HEIGHT,
        camera_height=BAR_HEIGHT + 0.3,
        arm_end=-float(cfg.arm_length),
        torso_end=-float(cfg.torso_length),
        leg_end=-float(cfg.leg_length),
        arm_mass=float(cfg.arm_mass),
        torso_mass=float(cfg.torso_mass),
        leg_mass=float(cfg.leg_mass),
        servo_kp=float(cfg.servo_kp),
        servo_kv=float(cfg.servo_kv),
        ctrl_low=-np.pi,
        ctrl_high=np.pi,
        force_low=-float(cfg.servo_torque_limit),
        force_high=float(cfg.servo_torque_limit),
    )
    return xml, common.ASSETS


def posture_targets(cfg: GiantSwingTaskConfig) -> np.ndarray:
    """Return the servo targets (shoulder, hip) in radians of each discrete action, [n, 2].

    Action ``i * len(hip_targets_deg) + j`` is shoulder target i with hip target j.
    """
    pairs = list(itertools.product(cfg.shoulder_targets_deg, cfg.hip_targets_deg))
    return np.deg2rad(np.asarray(pairs, dtype=float).reshape(-1, 2))


def initial_action(cfg: GiantSwingTaskConfig) -> int:
    """Return the discrete action nearest the hanging posture (both targets 0)."""
    return int(np.argmin(np.abs(posture_targets(cfg)).sum(axis=1)))


def load(
    task_config: GiantSwingTaskConfig | None = None,
    random=None,
    environment_kwargs: dict | None = None,
) -> control.Environment:
    """Return the giant-swing Environment (one episode = ``episode_steps`` control steps)."""
    cfg = task_config or GiantSwingTaskConfig()
    physics = Physics.from_xml_string(*get_model_and_assets(cfg))
    task = GiantSwing(cfg, random=random)
    kwargs = {"time_limit": cfg.episode_steps * cfg.control_period}
    kwargs.update(environment_kwargs or {})
    return control.Environment(physics, task, control_timestep=cfg.control_period, **kwargs)


class Physics(mujoco.Physics):
    """Physics simulation with named questions for the giant-swing domain."""

    def bar_angle(self) -> float:
        """Returns the unwrapped bar (hands) angle, 0 hanging down (rad)."""
        return float(self.named.data.qpos["hands"][0])

    def bar_velocity(self) -> float:
        """Returns the bar angle's rate (rad/s)."""
        return float(self.named.data.qvel["hands"][0])

    def joint_angles(self) -> np.ndarray:
        """Returns the shoulder and hip angles (rad)."""
        return self.named.data.qpos[list(SERVOS)].copy()

    def joint_velocities(self) -> np.ndarray:
        """Returns the rates of the bar, shoulder and hip angles (rad/s)."""
        return self.named.data.qvel[list(JOINTS)].copy()

    def bar_orientation(self) -> np.ndarray:
        """Returns the cosine and sine of the bar angle."""
        angle = self.bar_angle()
        return np.array([np.cos(angle), np.sin(angle)])

    def body_length(self) -> float:
        """Returns the distance from the bar to the toes when the body is straight (m)."""
        return float(-self.named.model.body_pos[["torso", "legs"], "z"].sum()) - float(
            self.named.model.site_pos["toe", "z"]
        )

    def link_lengths(self) -> tuple[float, float, float]:
        """Returns the arms', torso's and legs' lengths (m): hands to shoulder, to hip, to toe."""
        z = self.named.model.body_pos
        return (-float(z["torso", "z"]), -float(z["legs", "z"]),
                -float(self.named.model.site_pos["toe", "z"]))  # fmt: skip

    def toe_angle(self) -> float:
        """Returns the angle of the bar-to-toe line (rad, wrapped; 0 hanging straight down)."""
        qpos = self.named.data.qpos[list(JOINTS)]
        return float(discretise.toe_angle(qpos, self.link_lengths())[0])

    def toe_angle_rate(self) -> float:
        """Returns the rate of ``toe_angle`` (rad/s)."""
        qpos, qvel = self.named.data.qpos[list(JOINTS)], self.named.data.qvel[list(JOINTS)]
        return float(discretise.toe_angle_rate(qpos, qvel, self.link_lengths()))

    def toe_height(self) -> float:
        """Returns the toes' height above the bar (m, negative below it)."""
        return float(self.named.data.site_xpos["toe", "z"] - self.named.data.xpos["bar", "z"])

    def servo_targets(self) -> np.ndarray:
        """Returns the shoulder and hip servo targets (rad)."""
        return self.named.data.ctrl[list(SERVOS)].copy()


class GiantSwing(base.Task):
    """Pump energy from hanging still until the robot rotates round the bar."""

    def __init__(self, cfg: GiantSwingTaskConfig, random=None):
        """Initializes the task from its config; ``random`` as in every suite task."""
        self._cfg = cfg
        self._previous_bar_angle = 0.0
        super().__init__(random=random)

    def initialize_episode(self, physics: Physics) -> None:
        """Sets the robot hanging still: all angles, velocities and servo targets zero."""
        physics.named.data.qpos[list(JOINTS)] = 0.0
        physics.named.data.qvel[list(JOINTS)] = 0.0
        physics.named.data.ctrl[list(SERVOS)] = 0.0
        self._previous_bar_angle = 0.0
        super().initialize_episode(physics)

    def before_step(self, action, physics: Physics) -> None:
        """Remembers the bar angle (for the rotation reward) and applies the servo targets."""
        self._previous_bar_angle = physics.bar_angle()
        super().before_step(action, physics)

    def get_observation(self, physics: Physics) -> collections.OrderedDict:
        """Returns the bar angle as cos/sin, the joint angles and the three velocities."""
        obs = collections.OrderedDict()
        obs["bar_orientation"] = physics.bar_orientation()
        obs["joint_angles"] = physics.joint_angles()
        obs["velocity"] = physics.joint_velocities()
        return obs

    def get_reward(self, physics: Physics) -> float:
        """Returns the normalised toe height or the forward rotation, in [0, 1]."""
        if self._cfg.reward == "height":
            return height_reward(physics.toe_height(), physics.body_length())
        progress = physics.bar_angle() - self._previous_bar_angle
        return rotation_reward(progress, self._cfg.control_period)


def height_reward(toe_height, body_length):
    """Return (z_toe + L) / (2 L) clipped to [0, 1]: 0 toes straight down, 1 straight up."""
    return np.clip((np.asarray(toe_height) + body_length) / (2 * body_length), 0.0, 1.0)[()]


def rotation_reward(progress, control_period):
    """Return the forward bar rotation in one control step over ROTATION_SPEED's, in [0, 1]."""
    return np.clip(np.asarray(progress) / (ROTATION_SPEED * control_period), 0.0, 1.0)[()]
