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

import mujoco
import numpy as np

from lsq import engine as lockstep
from lsq.acrobot.config import AcrobotTaskConfig
from lsq.acrobot.discretise import discretise, n_actions, n_states
from lsq.acrobot.domain import HANGING, JOINTS, Geometry, get_model_and_assets, initial_positions
from lsq.engine import STATE_SPEC, StepOutcome, state_offsets
from lsq.metrics import GOAL_DROPPED_COLUMNS, GOAL_GREEDY_COLUMNS


def build_model(cfg: AcrobotTaskConfig | None = None) -> mujoco.MjModel:
    """Return the MjModel of the suite's acrobot (``cfg`` changes nothing of it)."""
    return mujoco.MjModel.from_xml_string(*get_model_and_assets())


class AcrobotDomain:
    """The acrobot for ``n_trials`` trials: model, controls, reward, discretiser, target."""

    has_target = True
    terminates = False  # episodes end by the clock only (outcome.terminal is None)
    # The bounds of one step's reward (LS-Q and UCB-Q normalise Q by them, lsq.td.agents).
    reward_bounds = (0.0, 1.0)
    joints = JOINTS
    # What the learning loop (lsq.td.learn) writes: the giant swing's rotation counts and
    # sustained-giant-swing flag mean nothing here; success (lsq.metrics) replaces them.
    dropped_columns = GOAL_DROPPED_COLUMNS
    greedy_columns = GOAL_GREEDY_COLUMNS

    def __init__(self, cfg: AcrobotTaskConfig, n_trials: int):
        self.cfg = cfg
        self.model = build_model(cfg)
        self.substeps = 1  # the suite's Environment: n_sub_steps = 1
        self.control_period = float(self.model.opt.timestep)
        if abs(self.control_period - cfg.control_period) > 1e-12:
            raise ValueError(
                f"the suite's acrobot steps {self.control_period} s, the config assumes "
                f"{cfg.control_period} s"
            )
        self.n_states = n_states(cfg)
        self.n_actions = n_actions(cfg)
        self.controls = np.asarray(cfg.torques, dtype=float).reshape(-1, 1)
        self.geometry = Geometry(self.model)
        offsets = state_offsets(self.model)
        qpos, qvel = offsets["qpos"], offsets["qvel"]
        self._qpos = [qpos + int(self.model.joint(j).qposadr[0]) for j in JOINTS]
        self._qvel = [qvel + int(self.model.joint(j).dofadr[0]) for j in JOINTS]
        self.n_trials = n_trials

    def metric_options(self) -> dict:
        """Return the EpisodeAccumulator options: the loop detector's window and period,
        and the success run (``success_time`` in steps)."""
        return {
            "window": self.cfg.loop_window,
            "max_period": self.cfg.loop_max_period,
            "success_steps": self.cfg.success_steps,
        }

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


class LockstepEngine(lockstep.LockstepEngine):
    """Steps ``n_trials`` acrobot trials in lockstep (``lsq.engine.LockstepEngine``).

    ``reset(initial=None)`` puts every trial still at ``initial`` (hanging by default);
    ``step(actions)`` applies one discrete torque per trial for one control step.
    """

    def __init__(self, cfg: AcrobotTaskConfig, n_trials: int, *, threads: int = 1):
        if n_trials < 1 or threads < 1:
            raise ValueError(f"need n_trials >= 1 and threads >= 1, got {n_trials}, {threads}")
        super().__init__(AcrobotDomain(cfg, n_trials), n_trials, threads=threads)
        self.cfg = cfg

    def observation(self) -> dict[str, np.ndarray]:
        """Return the suite's observation of every trial (``AcrobotDomain.observation``)."""
        return self.domain.observation(self.state)


def hanging_state(model: mujoco.MjModel, n: int) -> np.ndarray:
    """Return ``n`` state rows of the acrobot hanging still at time 0."""
    state = np.zeros((n, mujoco.mj_stateSize(model, STATE_SPEC)))
    qpos = state_offsets(model)["qpos"]
    for k, joint in enumerate(JOINTS):
        state[:, qpos + int(model.joint(joint).qposadr[0])] = HANGING[k]
    return state


def open_loop_physics(
    cfg: AcrobotTaskConfig, controls: np.ndarray, *, threads: int = 1, periods_per_call: int = 50
) -> np.ndarray:
    """Roll out elbow controls ``controls`` [n, control_steps, 1] open loop from hanging
    still; return the final states (``lsq.engine.open_loop_physics``)."""
    model = build_model(cfg)
    initial = hanging_state(model, controls.shape[0])
    return lockstep.open_loop_physics(
        model, 1, controls, initial, threads=threads, periods_per_call=periods_per_call
    )
