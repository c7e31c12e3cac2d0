"""The giant-swing domain of the lockstep engine (``lsq.engine``), and its engine.

``GiantSwingDomain`` tells the generic engine what the giant swing is: its MJCF
(``lsq.swing.domain``), the servo targets of each discrete posture action, the start
(hanging still, every servo target 0), the reward (normalised toe height, or forward
bar rotation) and the discretisation (``lsq.swing.discretise``); the metrics' angle is
the bar angle.  ``LockstepEngine(cfg, n_trials, threads=...)`` is the generic engine
with this domain; its import path and results are those of the engine before the
split (``tests/test_swing_engine.py``).

Equivalence: a trial's trajectory is bitwise the one the dm_control ``Environment`` of
``lsq.swing.domain.load`` produces for the same actions (``tests/test_swing_engine.py``
checks the states bitwise and the rewards to 1e-12), and it does not depend on the other
trials of the chunk, on the chunk size or on the thread count.
"""

from __future__ import annotations

import mujoco
import numpy as np

from lsq import engine as lockstep
from lsq.engine import (  # noqa: F401  (the names this module has always exported)
    CONTROL_SPEC,
    MAX_ABS_STATE,
    STATE_SPEC,
    SimulationDiverged,
    StepOutcome,
    state_offsets,
)
from lsq.metrics import giant_window_steps
from lsq.swing.config import GiantSwingTaskConfig
from lsq.swing.discretise import Discretiser, n_actions, n_states, toe_angle_and_rate
from lsq.swing.domain import (
    JOINTS,
    ROTATION_SPEED,
    get_model_and_assets,
    initial_action,
    posture_targets,
)


def build_model(cfg: GiantSwingTaskConfig) -> mujoco.MjModel:
    """Return the MjModel of the giant-swing domain for ``cfg``."""
    return mujoco.MjModel.from_xml_string(*get_model_and_assets(cfg))


class GiantSwingDomain:
    """The giant swing for ``n_trials`` trials: model, controls, reward, discretiser.

    Reward (in [0, 1]): ``height``: (z_toe + L) / (2 L) with z_toe = -sum_k l_k
    cos(theta_1 + ... + theta_k) (relative angles, 0 straight down) and L the body
    length; ``rotation``: (theta_bar - theta_bar,previous) / (ROTATION_SPEED x period).
    """

    has_target = False
    terminates = False  # episodes end by the clock only (outcome.terminal is None)
    # The bounds of one step's reward (LS-Q and UCB-Q normalise Q by them, lsq.td.agents).
    reward_bounds = (0.0, 1.0)
    joints = JOINTS  # the hinges whose qpos/qvel a recorded trajectory holds
    # What the learning loop (lsq.td.learn) writes: every metric of lsq.metrics,
    # and the greedy evaluation's columns with the metric each holds.
    dropped_columns: tuple[str, ...] = ()
    greedy_columns = {
        "greedy_reward": "total_reward",
        "greedy_rotations": "rotations",
        "greedy_stagnant": "stagnant",
        "greedy_giant_swing": "giant_swing",
        "greedy_loop_period": "loop_period",
    }

    def __init__(self, cfg: GiantSwingTaskConfig, n_trials: int):
        self.cfg = cfg
        self.model = build_model(cfg)
        self.substeps = cfg.substeps
        self.control_period = cfg.control_period
        self.n_states = n_states(cfg)
        self.n_actions = n_actions(cfg)
        self.controls = posture_targets(cfg)
        offsets = state_offsets(self.model)
        qpos, qvel = offsets["qpos"], offsets["qvel"]
        hands = self.model.joint("hands")
        self._bar_qpos = qpos + int(hands.qposadr[0])
        self._bar_qvel = qvel + int(hands.dofadr[0])
        order = [self.model.joint(name).qposadr[0] for name in ("hands", "shoulder", "hip")]
        self._link_qpos = [qpos + int(i) for i in order]
        self._lengths = (cfg.arm_length, cfg.torso_length, cfg.leg_length)
        self._body_length = cfg.body_length
        self._rotation_scale = 1.0 / (ROTATION_SPEED * cfg.control_period)
        self._height = cfg.reward == "height"
        self._discretise = Discretiser(cfg, n_trials)
        # task.state_angle=toe: the state's bins and sign are of the bar-to-toe line
        self._toe_state = cfg.state_angle == "toe"
        self._qpos_slice = slice(qpos + int(order[0]), qpos + int(order[0]) + 3)
        self._qvel_slice = slice(qvel + int(order[0]), qvel + int(order[0]) + 3)
        self.state_angle = np.zeros(n_trials)  # the angle and rate the state is built from
        self.state_rate = np.zeros(n_trials)
        self._initial_action = initial_action(cfg)
        self._posture = np.empty(n_trials, dtype=np.int64)
        self._previous_angle = np.empty(n_trials)
        self._scratch = np.empty(n_trials)
        self._scratch2 = np.empty(n_trials)

    def metric_options(self) -> dict:
        """Return the EpisodeAccumulator options of this domain (its giant-swing window)."""
        return {"giant_window": giant_window_steps(self.control_period)}

    def draw_initial(self, rngs) -> None:
        """Return the episode's initial state: None, always hanging still (draws nothing)."""
        return None

    def reset(self, state: np.ndarray, out: StepOutcome, initial=None) -> None:
        """Hanging still: every angle, velocity and servo target 0 (``initial`` unused)."""
        if initial is not None:
            raise ValueError("the giant swing always starts hanging still (no initial state)")
        if len(state) != len(self._posture):  # the loop resets a subset only where
            # episodes end early, which the giant swing's never do
            raise NotImplementedError(
                "the giant swing resets every trial at once (its episodes never end early): "
                f"asked to reset {len(state)} of {len(self._posture)} trials"
            )
        self._posture[...] = self._initial_action
        out.angle[...] = 0.0
        out.velocity[...] = 0.0
        out.rewards[...] = 0.0
        self.state_angle[...] = 0.0
        self.state_rate[...] = 0.0
        self._discretise(out.angle, out.velocity, self._posture, out.states)

    def observe(self, state: np.ndarray, actions: np.ndarray, out: StepOutcome) -> None:
        """Fill ``out`` from the state rows reached by ``actions`` (the new posture)."""
        np.copyto(self._previous_angle, out.angle)
        np.copyto(self._posture, actions)
        np.copyto(out.angle, state[:, self._bar_qpos])
        np.copyto(out.velocity, state[:, self._bar_qvel])
        self._reward(state, out)
        if self._toe_state:
            qpos, qvel = state[:, self._qpos_slice], state[:, self._qvel_slice]
            self.state_angle[...], self.state_rate[...] = toe_angle_and_rate(
                qpos, qvel, self._lengths
            )
        else:
            np.copyto(self.state_angle, out.angle)
            np.copyto(self.state_rate, out.velocity)
        self._discretise(self.state_angle, self.state_rate, self._posture, out.states)

    def toe_height(self, state: np.ndarray, height: np.ndarray) -> None:
        """Write each trial's toe height above the bar (m) into ``height``."""
        # z_toe = -sum_k l_k cos(theta_1 + ... + theta_k): angles are relative, 0 = straight down.
        angle, term = self._scratch, self._scratch2
        height[...] = 0.0
        angle[...] = 0.0
        for column, length in zip(self._link_qpos, self._lengths, strict=True):
            np.add(angle, state[:, column], out=angle)
            np.cos(angle, out=term)
            term *= length
            height -= term

    def _reward(self, state: np.ndarray, out: StepOutcome) -> None:
        r = out.rewards
        if self._height:
            self.toe_height(state, r)
            r += self._body_length
            r *= 1.0 / (2 * self._body_length)
        else:
            np.subtract(out.angle, self._previous_angle, out=r)
            r *= self._rotation_scale
        np.clip(r, 0.0, 1.0, out=r)


class LockstepEngine(lockstep.DomainEngine):
    """Steps ``n_trials`` giant-swing trials in lockstep (``lsq.engine.LockstepEngine``).

    ``reset()`` puts every trial hanging still and returns the discrete states;
    ``step(actions)`` applies one discrete action per trial for one control period and
    returns a ``StepOutcome`` whose arrays are overwritten by the next call (copy what you
    keep).  Raises ``SimulationDiverged`` rather than return a diverged state.
    """

    DOMAIN = GiantSwingDomain

    def __init__(self, cfg: GiantSwingTaskConfig, n_trials: int, *, threads: int = 1):
        super().__init__(cfg, n_trials, threads=threads)
        self.targets = self.domain.controls

    def toe_height(self) -> np.ndarray:
        """Return each trial's toe height above the bar (m), by the chain's kinematics."""
        height = np.zeros(self.n_trials)
        self.domain.toe_height(self.state, height)
        return height


def open_loop_physics(
    cfg: GiantSwingTaskConfig,
    controls: np.ndarray,
    *,
    threads: int = 1,
    periods_per_call: int = 50,
) -> np.ndarray:
    """Roll out servo targets ``controls`` [n, control_steps, nu] open loop from hanging
    still; return the final states (``lsq.engine.open_loop_physics``)."""
    model = build_model(cfg)
    initial = np.zeros((controls.shape[0], mujoco.mj_stateSize(model, STATE_SPEC)))
    return lockstep.open_loop_physics(
        model, cfg.substeps, controls, initial, threads=threads, periods_per_call=periods_per_call
    )
