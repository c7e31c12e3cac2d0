"""Lockstep engine: many giant-swing trials stepped together, MuJoCo running them in C.

All trials of a chunk share one state array ``[n_trials, nstate]`` (MuJoCo's
mjSTATE_FULLPHYSICS rows: time, qpos, qvel).  Each control step, the discrete actions
become servo targets held for the control period, ``mujoco.rollout`` advances every trial
by ``substeps`` physics steps on a persistent thread pool (one MjData per thread), and
reward and discretisation are computed vectorised from the new state.

Equivalence: a trial's trajectory is bitwise the one the dm_control ``Environment`` of
``lsq.swing.domain.load`` produces for the same actions (``tests/test_swing_engine.py``
checks the states bitwise and the rewards to 1e-12), and it does not depend on the other
trials of the chunk, on the chunk size or on the thread count (each rollout is
independent and every vectorised operation is elementwise).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.discretise import Discretiser, n_actions, n_states, toe_angle, toe_angle_rate
from lsq.swing.domain import (
    ROTATION_SPEED,
    get_model_and_assets,
    initial_action,
    posture_targets,
)

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS.value
CONTROL_SPEC = mujoco.mjtState.mjSTATE_CTRL.value
# A state this large is diverged (no real swing gets near); MuJoCo itself warns at 1e10.
MAX_ABS_STATE = 1e6


class SimulationDiverged(RuntimeError):
    """MuJoCo produced NaN, a huge value or a warning in one trial (the message names which)."""

    def __init__(self, trial: int, step: int, detail: str = ""):
        self.trial = trial
        self.step = step
        super().__init__(f"simulation diverged in trial {trial} at control step {step} {detail}")


@dataclass
class StepOutcome:
    """What one control step of every trial produced (arrays are [n_trials], reused per step)."""

    states: np.ndarray  # int64 discrete state after the step
    rewards: np.ndarray  # float reward of the step, in [0, 1]
    bar_angle: np.ndarray  # unwrapped bar angle after the step (rad)
    bar_velocity: np.ndarray  # bar angular velocity after the step (rad/s)


def build_model(cfg: GiantSwingTaskConfig) -> mujoco.MjModel:
    """Return the MjModel of the giant-swing domain for ``cfg``."""
    return mujoco.MjModel.from_xml_string(*get_model_and_assets(cfg))


def state_offsets(model: mujoco.MjModel) -> dict[str, int]:
    """Return the column of time, qpos and qvel in a mjSTATE_FULLPHYSICS row."""
    time = mujoco.mjtState.mjSTATE_TIME.value
    qpos = mujoco.mjtState.mjSTATE_QPOS.value
    return {
        "time": 0,
        "qpos": mujoco.mj_stateSize(model, time),
        "qvel": mujoco.mj_stateSize(model, time | qpos),
    }


class LockstepEngine:
    """Steps ``n_trials`` giant-swing trials in lockstep; see the module docstring.

    ``reset()`` puts every trial hanging still and returns the discrete states;
    ``step(actions)`` applies one discrete action per trial for one control period and
    returns a ``StepOutcome`` whose arrays are overwritten by the next call (copy what you
    keep).  Raises ``SimulationDiverged`` rather than return a diverged state.
    """

    def __init__(self, cfg: GiantSwingTaskConfig, n_trials: int, *, threads: int = 1):
        if n_trials < 1 or threads < 1:
            raise ValueError(f"need n_trials >= 1 and threads >= 1, got {n_trials}, {threads}")
        self.cfg = cfg
        self.n_trials = n_trials
        self.threads = threads
        self.n_states = n_states(cfg)
        self.n_actions = n_actions(cfg)
        self.model = build_model(cfg)
        self.substeps = cfg.substeps
        self.targets = posture_targets(cfg)
        self._data = [mujoco.MjData(self.model) for _ in range(threads)]
        self._models = [self.model] * n_trials
        self._pool = rollout.Rollout(nthread=threads if threads > 1 else 0)
        self._chunk = -(-n_trials // (2 * threads))  # few tasks: little dispatch overhead
        nstate = mujoco.mj_stateSize(self.model, STATE_SPEC)
        offsets = state_offsets(self.model)
        self._qpos, self._qvel = offsets["qpos"], offsets["qvel"]
        hands = self.model.joint("hands")
        self._bar_qpos = self._qpos + int(hands.qposadr[0])
        self._bar_qvel = self._qvel + int(hands.dofadr[0])
        order = [self.model.joint(name).qposadr[0] for name in ("hands", "shoulder", "hip")]
        self._link_qpos = [self._qpos + int(i) for i in order]
        self._lengths = (cfg.arm_length, cfg.torso_length, cfg.leg_length)
        self._body_length = cfg.body_length
        self._rotation_scale = 1.0 / (ROTATION_SPEED * cfg.control_period)
        self._height = cfg.reward == "height"
        self._discretise = Discretiser(cfg, n_trials)
        self._toe_state = cfg.state_angle == "toe"
        self._qpos_slice = slice(self._qpos, self._qpos + 3)
        self._qvel_slice = slice(self._qvel, self._qvel + 3)
        self.state_angle = np.zeros(n_trials)  # the angle and rate the state is built from
        self.state_rate = np.zeros(n_trials)
        self._initial_action = initial_action(cfg)
        # Preallocated buffers: the inner loop allocates nothing.
        self.state = np.zeros((n_trials, nstate))
        self._trajectory = np.empty((n_trials, self.substeps, nstate))
        self._sensordata = np.empty((n_trials, self.substeps, 0))
        self._control = np.empty((n_trials, self.substeps, self.model.nu))
        self._ctrl = np.empty((n_trials, self.model.nu))
        self._posture = np.empty(n_trials, dtype=np.int64)
        self._previous_angle = np.empty(n_trials)
        self._scratch = np.empty(n_trials)
        self._scratch2 = np.empty(n_trials)
        self._finite = np.empty((n_trials, nstate), dtype=bool)
        self.step_count = 0
        self.outcome = StepOutcome(
            states=np.empty(n_trials, dtype=np.int64),
            rewards=np.empty(n_trials),
            bar_angle=np.empty(n_trials),
            bar_velocity=np.empty(n_trials),
        )

    def close(self) -> None:
        """Stops the thread pool."""
        if self._pool is not None:
            self._pool.close()
            self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def reset(self) -> np.ndarray:
        """Put every trial hanging still (all zero, servo targets 0); return the states."""
        self.state[...] = 0.0
        self._posture[...] = self._initial_action
        self.step_count = 0
        out = self.outcome
        out.bar_angle[...] = 0.0
        out.bar_velocity[...] = 0.0
        out.rewards[...] = 0.0
        self.state_angle[...] = 0.0
        self.state_rate[...] = 0.0
        self._discretise(out.bar_angle, out.bar_velocity, self._posture, out.states)
        return out.states.copy()

    def step(self, actions: np.ndarray) -> StepOutcome:
        """Apply ``actions`` (int [n_trials]) for one control period; return the outcome."""
        out = self.outcome
        np.copyto(self._previous_angle, out.bar_angle)
        np.take(self.targets, actions, axis=0, out=self._ctrl)
        self._control[...] = self._ctrl[:, None, :]
        self._pool.rollout(
            self._models,
            self._data,
            self.state,
            self._control,
            control_spec=CONTROL_SPEC,
            skip_checks=True,
            nstep=self.substeps,
            state=self._trajectory,
            sensordata=self._sensordata,
            chunk_size=self._chunk,
        )
        np.copyto(self.state, self._trajectory[:, -1, :])
        self.step_count += 1
        self._check(self.state)
        np.copyto(self._posture, actions)
        np.copyto(out.bar_angle, self.state[:, self._bar_qpos])
        np.copyto(out.bar_velocity, self.state[:, self._bar_qvel])
        self._reward(out)
        if self._toe_state:
            qpos, qvel = self.state[:, self._qpos_slice], self.state[:, self._qvel_slice]
            self.state_angle[...] = toe_angle(qpos, self._lengths)[0]
            self.state_rate[...] = toe_angle_rate(qpos, qvel, self._lengths)
        else:
            np.copyto(self.state_angle, out.bar_angle)
            np.copyto(self.state_rate, out.bar_velocity)
        self._discretise(self.state_angle, self.state_rate, self._posture, out.states)
        return out

    def toe_height(self) -> np.ndarray:
        """Return each trial's toe height above the bar (m), by the chain's kinematics."""
        height = np.zeros(self.n_trials)
        self._toe_height(height)
        return height

    def _toe_height(self, height: np.ndarray) -> None:
        # z_toe = -sum_k l_k cos(theta_1 + ... + theta_k): angles are relative, 0 = straight down.
        angle, term = self._scratch, self._scratch2
        height[...] = 0.0
        angle[...] = 0.0
        for column, length in zip(self._link_qpos, self._lengths, strict=True):
            np.add(angle, self.state[:, column], out=angle)
            np.cos(angle, out=term)
            term *= length
            height -= term

    def _reward(self, out: StepOutcome) -> None:
        r = out.rewards
        if self._height:
            self._toe_height(r)
            r += self._body_length
            r *= 1.0 / (2 * self._body_length)
        else:
            np.subtract(out.bar_angle, self._previous_angle, out=r)
            r *= self._rotation_scale
        np.clip(r, 0.0, 1.0, out=r)

    def _check(self, state: np.ndarray) -> None:
        # rollout stops a trial at MuJoCo's first warning (NaN, Inf or > 1e10), leaving the
        # time short of the period's end, and a diverged trial holds NaN or huge values.
        np.isfinite(state, out=self._finite)
        ok = self._finite.all(axis=1)
        ok &= np.abs(state[:, 1:]).max(axis=1) < MAX_ABS_STATE
        expected_time = self.step_count * self.cfg.control_period
        ok &= state[:, 0] > expected_time - 0.5 * self.cfg.timestep
        if not ok.all():
            trial = int(np.flatnonzero(~ok)[0])
            raise SimulationDiverged(trial, self.step_count, f"(state {state[trial].tolist()})")

    def physics_state(self) -> np.ndarray:
        """Return a copy of the MuJoCo state rows (time, qpos, qvel) of every trial."""
        return self.state.copy()


def open_loop_physics(
    cfg: GiantSwingTaskConfig,
    controls: np.ndarray,
    *,
    threads: int = 1,
    periods_per_call: int = 50,
) -> np.ndarray:
    """Roll out servo targets ``controls`` [n, control_steps, nu] open loop; return final states.

    The physics-only baseline of the benchmark: the same model, threads and substeps as
    the engine, but no agent and no per-step Python work (``periods_per_call`` control
    periods per ``mujoco.rollout`` call).
    """
    model = build_model(cfg)
    n, steps, nu = controls.shape
    substeps = cfg.substeps
    data = [mujoco.MjData(model) for _ in range(threads)]
    nstate = mujoco.mj_stateSize(model, STATE_SPEC)
    state = np.zeros((n, nstate))
    per_call = min(periods_per_call, steps)
    trajectory = np.empty((n, per_call * substeps, nstate))
    sensordata = np.empty((n, per_call * substeps, 0))
    control = np.empty((n, per_call * substeps, nu))
    models = [model] * n
    with rollout.Rollout(nthread=threads if threads > 1 else 0) as pool:
        for start in range(0, steps, per_call):
            count = min(per_call, steps - start)
            if count != per_call:
                trajectory = np.empty((n, count * substeps, nstate))
                sensordata = np.empty((n, count * substeps, 0))
                control = np.empty((n, count * substeps, nu))
            control.reshape(n, count, substeps, nu)[...] = controls[
                :, start : start + count, None, :
            ]
            pool.rollout(
                models,
                data,
                state,
                control,
                control_spec=CONTROL_SPEC,
                skip_checks=True,
                nstep=count * substeps,
                state=trajectory,
                sensordata=sensordata,
                chunk_size=-(-n // (2 * threads)),
            )
            state = np.ascontiguousarray(trajectory[:, -1, :])
    return state
