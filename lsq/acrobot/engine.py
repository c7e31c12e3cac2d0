"""The acrobot domain of the lockstep engine (``lsq.engine``), and its engine.

``AcrobotDomain`` tells the generic engine what the acrobot is: the suite's model
(``lsq.acrobot.domain``), the elbow control of each discrete torque, the start (hanging
still, or given positions), the suite task's reward and the discretisation
(``lsq.acrobot.discretise``).  The metrics' angle is the upper arm's, measured from
hanging (q_shoulder - pi, unwrapped), and a trial is at the target when the tip is
inside the target sphere (d <= r).  One control step is one physics step (the suite's).

Equivalence: a trial's trajectory is bitwise the one ``dm_control.suite.load("acrobot",
task)`` produces from the same initial state for the same actions
(``tests/test_acrobot_engine.py``: states bitwise, rewards and observations to 1e-12).
"""

from __future__ import annotations

import numpy as np

from lsq import engine as lockstep
from lsq.acrobot.config import AcrobotTaskConfig
from lsq.acrobot.discretise import discretise, n_actions, n_states
from lsq.acrobot.domain import HANGING, JOINTS, Geometry, get_model_and_assets, initial_positions
from lsq.engine import StepOutcome
from lsq.tabular import SuiteDomain


class AcrobotDomain(SuiteDomain):
    """The acrobot for ``n_trials`` trials: model, controls, reward, discretiser, target
    (the suite domains' common part: ``lsq.tabular.SuiteDomain``)."""

    suite = "acrobot"
    joints = JOINTS
    start = HANGING
    model_and_assets = staticmethod(get_model_and_assets)

    def __init__(self, cfg: AcrobotTaskConfig, n_trials: int):
        super().__init__(cfg, n_trials, cfg.torques)
        self.n_states = n_states(cfg)
        self.n_actions = n_actions(cfg)
        self.geometry = Geometry(self.model)

    def draw_initial(self, rngs):
        """Return the episode's initial positions (None: hanging still), see
        ``lsq.acrobot.domain.initial_positions``."""
        return initial_positions(self.cfg, rngs)

    def reset(self, state: np.ndarray, out: StepOutcome, initial=None) -> None:
        """Still at ``initial`` [n, 2] (q_shoulder, q_elbow), by default hanging straight down;
        the reward and target flag of the start are those of its position."""
        positions = np.broadcast_to(
            np.asarray(HANGING if initial is None else initial, dtype=float), (len(state), 2)
        )
        for k, column in enumerate(self._qpos):
            state[:, column] = positions[:, k]
        self.observe(state, None, out)

    def observe(self, state: np.ndarray, actions, out: StepOutcome) -> None:
        """Fill ``out`` from the state rows (the actions do not enter the state)."""
        shoulder, elbow = state[:, self._qpos[0]], state[:, self._qpos[1]]
        shoulder_rate, elbow_rate = state[:, self._qvel[0]], state[:, self._qvel[1]]
        distance = self.geometry.tip_distance(shoulder, elbow)
        out.rewards[...] = self.geometry.reward(self.cfg, distance)
        np.less_equal(distance, self.geometry.target_radius, out=out.at_target)
        np.subtract(shoulder, np.pi, out=out.angle)
        np.copyto(out.velocity, shoulder_rate)
        out.states[...] = discretise(self.cfg, shoulder, elbow, shoulder_rate, elbow_rate)

    def observation(self, state: np.ndarray) -> dict[str, np.ndarray]:
        """Return the suite's observation of each trial: ``orientations`` [n, 4] (the x and z
        components of both links' z axes: sin q_1, sin q_12, cos q_1, cos q_12) and
        ``velocity`` [n, 2] (qvel)."""
        shoulder = state[:, self._qpos[0]]
        total = shoulder + state[:, self._qpos[1]]
        orientations = np.stack(
            [np.sin(shoulder), np.sin(total), np.cos(shoulder), np.cos(total)], axis=1
        )
        velocity = state[:, self._qvel].copy()
        return {"orientations": orientations, "velocity": velocity}

    def tip_distance(self, state: np.ndarray) -> np.ndarray:
        """Return each trial's tip-to-target distance (m)."""
        return self.geometry.tip_distance(state[:, self._qpos[0]], state[:, self._qpos[1]])


class LockstepEngine(lockstep.DomainEngine):
    """Steps ``n_trials`` acrobot trials in lockstep (``lsq.engine.LockstepEngine``).

    ``reset(initial=None)`` puts every trial still at ``initial`` (hanging by default);
    ``step(actions)`` applies one discrete torque per trial for one control step.
    """

    DOMAIN = AcrobotDomain

    def observation(self) -> dict[str, np.ndarray]:
        """Return the suite's observation of every trial (``AcrobotDomain.observation``)."""
        return self.domain.observation(self.state)


# The suite's model, its state rows hanging still at time 0, and the benchmarks' open loop
# of elbow controls [n, control_steps, 1] from hanging still (lsq.tabular.SuiteDomain).
build_model = AcrobotDomain.build_model
hanging_state = AcrobotDomain.start_state
open_loop_physics = AcrobotDomain.open_loop_physics
