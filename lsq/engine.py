"""Lockstep engine: many trials of one MuJoCo domain stepped together, MuJoCo running them in C.

All trials of a chunk share one state array ``[n_trials, nstate]`` (MuJoCo's
mjSTATE_FULLPHYSICS rows: time, qpos, qvel, ...).  Each control step, the discrete
actions become the domain's controls held for the control period, ``mujoco.rollout``
advances every trial by ``substeps`` physics steps on a persistent thread pool (one
MjData per thread), and the domain computes reward, discrete state and the metrics'
angle vectorised from the new state rows.

The engine knows nothing of a particular robot: a *domain* object (``Domain`` below)
supplies the model, the action -> control table, the initial state, and what a state
row means (reward, discretisation, the angle the metrics read).  ``lsq.swing.engine``
(the giant swing), ``lsq.acrobot.engine`` (dm_control's acrobot) and
``lsq.cartpole.engine`` (dm_control's cartpole swing-up) are the MuJoCo domains; each
keeps a ``LockstepEngine(cfg, n_trials, threads=...)`` of its own, a ``DomainEngine``
naming its domain class, that builds its domain and hands it here (what the dm_control
suite's domains share is ``lsq.tabular.SuiteDomain``).  Gymnasium's Acrobot-v1
(``lsq.acrobot_v1.engine``) has no MuJoCo model: its own numpy engine keeps the same
contract (and ``StepOutcome``), as do ``lsq.gym_task.engine``, any gymnasium environment
through gymnasium's vector API, and ``lsq.dm_suite.engine``, any dm_control suite task
on the suite's own environments.

Episodes that end: ``reset_trials(mask, initial)`` puts some trials at their start and
leaves the others running (each trial's clock, and the divergence check's expected time,
count from its own reset); a domain with ``terminates = True`` fills
``outcome.terminal``.

Warm-started solver: ``mujoco.rollout`` starts MuJoCo's constraint solver from zero
every call (its output rows hold no ``qacc_warmstart``), while dm_control's
``Environment`` keeps one MjData and so warm-starts it from the previous step's
acceleration.  The two agree bitwise while no constraint is active (the giant swing and
the acrobot, whose tests hold them bitwise to their environments on ``mujoco.rollout``),
not where one is (the cartpole's end stops).  A domain with ``warmstart = True`` is
therefore stepped by ``mujoco.batch.Batch`` instead: each trial is a persistent
mjSTATE_INTEGRATION row (FULLPHYSICS plus warmstart and controls), stepped as a loop
over one MjData per trial would be, bitwise at any thread count; the engine's ``state``
stays the FULLPHYSICS rows, written into the batch's rows before each step and read
back after it, and a reset (``reset``, ``reset_trials``) runs ``mj_resetData`` on the
reset rows (warmstart zero), as dm_control's reset does.  Without the attribute
(default False) a domain runs on ``mujoco.rollout`` as described above.

Equivalence: a trial's trajectory is bitwise the one its domain's dm_control
``Environment`` produces for the same actions (the domains' tests check the states
bitwise and the rewards to 1e-12), and it does not depend on the other trials of the
chunk, on the chunk size or on the thread count (each rollout or batch row is
independent and every vectorised operation is elementwise).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Protocol

import mujoco
import numpy as np
from mujoco import batch, rollout

from lsq import registry

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS.value
CONTROL_SPEC = mujoco.mjtState.mjSTATE_CTRL.value
# The row of a mujoco.batch.Batch simulation (FULLPHYSICS, warmstart, controls, ...).
BATCH_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION.value
# A state this large is diverged (no real swing gets near); MuJoCo itself warns at 1e10.
MAX_ABS_STATE = 1e6
# MuJoCo's warnings of a bad state (NaN, Inf or > 1e10 in qpos, qvel, qacc): consecutive.
BAD_STATE_WARNINGS = slice(
    mujoco.mjtWarning.mjWARN_BADQPOS.value, mujoco.mjtWarning.mjWARN_BADQACC.value + 1
)


class SimulationDiverged(RuntimeError):
    """MuJoCo produced NaN, a huge value or a warning in one trial (the message names which)."""

    def __init__(self, trial: int, step: int, detail: str = ""):
        self.trial = trial
        self.step = step
        super().__init__(f"simulation diverged in trial {trial} at control step {step} {detail}")


@dataclass
class StepOutcome:
    """What one control step of every trial produced (arrays are [n_trials], reused per step).

    ``angle`` is the domain's metric angle (unwrapped, 0 hanging straight down: the
    metrics count rotations and amplitudes of it); ``at_target`` is None for a domain
    without a goal region, else whether each trial is in it after the step.
    """

    states: np.ndarray  # int64 discrete state after the step
    rewards: np.ndarray  # float reward of the step, in the domain's reward_bounds
    angle: np.ndarray  # the metric angle after the step (rad)
    velocity: np.ndarray  # its rate after the step (rad/s)
    at_target: np.ndarray | None = None  # bool, in the goal region after the step
    terminal: np.ndarray | None = None  # bool, a terminal state reached (None: never ends early)

    @classmethod
    def zeros(cls, n_trials: int, *, target: bool, terminal: bool) -> StepOutcome:
        """Return an outcome of ``n_trials`` trials, all zero (``at_target`` and
        ``terminal`` arrays only where the domain has a goal region / ends early)."""
        return cls(
            states=np.zeros(n_trials, dtype=np.int64),
            rewards=np.zeros(n_trials),
            angle=np.zeros(n_trials),
            velocity=np.zeros(n_trials),
            at_target=np.zeros(n_trials, dtype=bool) if target else None,
            terminal=np.zeros(n_trials, dtype=bool) if terminal else None,
        )

    @property
    def bar_angle(self) -> np.ndarray:
        """The giant swing's name of ``angle`` (its bar angle)."""
        return self.angle

    @property
    def bar_velocity(self) -> np.ndarray:
        """The giant swing's name of ``velocity``."""
        return self.velocity


class Domain(Protocol):
    """What a domain supplies to the engine (one instance per engine: it may preallocate).

    ``reset(state, out, initial)`` writes the initial state rows (zeroed by the engine)
    and fills ``out`` for them; ``observe(state, actions, out)`` fills ``out`` (reward,
    discrete state, angle, ...) from the state rows reached by ``actions``.  ``initial``
    is a domain-specific array of initial positions or None (its default start).
    An optional class attribute ``warmstart = True`` steps the domain on
    ``mujoco.batch.Batch``, carrying each trial's solver warmstart (module docstring).
    """

    model: mujoco.MjModel
    substeps: int
    control_period: float
    n_states: int
    n_actions: int
    controls: np.ndarray  # [n_actions, nu]: the ctrl of each discrete action

    def reset(self, state: np.ndarray, out: StepOutcome, initial) -> None: ...

    def observe(self, state: np.ndarray, actions: np.ndarray, out: StepOutcome) -> None: ...


def state_offsets(model: mujoco.MjModel) -> dict[str, int]:
    """Return the column of time, qpos and qvel in a mjSTATE_FULLPHYSICS row."""
    time = mujoco.mjtState.mjSTATE_TIME.value
    qpos = mujoco.mjtState.mjSTATE_QPOS.value
    return {
        "time": 0,
        "qpos": mujoco.mj_stateSize(model, time),
        "qvel": mujoco.mj_stateSize(model, time | qpos),
    }


def spec_columns(model: mujoco.MjModel, spec: int, within: int) -> np.ndarray:
    """Return the columns that the components of ``spec`` occupy in a state row of
    ``within`` (a superset of ``spec``): MuJoCo lays a row out component by component, in
    the order of their mjtState bits."""
    columns = []
    bit = 1
    while bit <= within:
        if within & bit:
            start = mujoco.mj_stateSize(model, within & (bit - 1))
            size = mujoco.mj_stateSize(model, bit)
            if spec & bit:
                columns.extend(range(start, start + size))
        bit <<= 1
    return np.asarray(columns, dtype=np.intp)


def domains() -> dict[str, str]:
    """Return {task name: the module of its domain}, each exposing
    ``LockstepEngine(cfg, n_trials, threads=)``: every task of ``lsq.registry`` with an
    ``engine`` (also as the module attribute ``DOMAINS``)."""
    return {name: spec.engine for name, spec in registry.tasks().items() if spec.engine}


def __getattr__(name: str):
    if name == "DOMAINS":
        return domains()
    raise AttributeError(f"module 'lsq.engine' has no attribute {name!r}")


def check_chunk(n_trials: int, threads: int) -> None:
    """Refuse a chunk of no trials or an engine of no threads (every engine's contract)."""
    if n_trials < 1 or threads < 1:
        raise ValueError(f"need n_trials >= 1 and threads >= 1, got {n_trials}, {threads}")


def open_engine(cfg, n_trials: int, *, threads: int = 1, variants=None) -> LockstepEngine:
    """Return the lockstep engine of the task ``cfg`` (by ``cfg.name``, see ``domains``).

    ``variants``: (task config, trials) of consecutive groups of the trials, configs that
    differ from ``cfg`` only in its ``state_fields`` (the tabular state), for an engine
    that takes them (its task config declares ``state_fields``); None: every trial
    ``cfg``'s."""
    known = domains()
    if cfg.name not in known:
        raise ValueError(f"task {cfg.name!r} has no lockstep domain (known: {sorted(known)})")
    engine = importlib.import_module(known[cfg.name]).LockstepEngine
    if variants is None:
        return engine(cfg, n_trials, threads=threads)
    if not getattr(type(cfg), "state_fields", ()):
        raise ValueError(f"task {cfg.name!r} declares no state_fields: no state variants")
    return engine(cfg, n_trials, threads=threads, variants=variants)


class LockstepEngine:
    """Steps ``n_trials`` trials of ``domain`` in lockstep; see the module docstring.

    ``reset()`` puts every trial in the domain's initial state and returns the discrete
    states, ``reset_trials(mask)`` only some of them (episodes that end at different
    steps); ``step(actions)`` applies one discrete action per trial for one control period
    and returns a ``StepOutcome`` whose arrays are overwritten by the next call (copy what
    you keep).  Raises ``SimulationDiverged`` rather than return a diverged state.
    """

    def __init__(self, domain: Domain, n_trials: int, *, threads: int = 1):
        check_chunk(n_trials, threads)
        self.domain = domain
        self.n_trials = n_trials
        self.threads = threads
        self.n_states = domain.n_states
        self.n_actions = domain.n_actions
        self.model = domain.model
        self.substeps = domain.substeps
        self.control_period = domain.control_period
        self._timestep = float(self.model.opt.timestep)
        self._controls = np.asarray(domain.controls, dtype=float)
        self.warmstart = bool(getattr(domain, "warmstart", False))
        self._pool = self._batch = None
        nstate = mujoco.mj_stateSize(self.model, STATE_SPEC)
        # Preallocated buffers: the inner loop allocates nothing.
        self.state = np.zeros((n_trials, nstate))
        self._ctrl = np.empty((n_trials, self.model.nu))
        if self.warmstart:
            self._batch = batch.Batch(self.model, n_trials, nthread=threads)
            self._rows = self._batch.state  # [n_trials, mjSTATE_INTEGRATION]
            if self._rows.shape[1] != mujoco.mj_stateSize(self.model, BATCH_SPEC):
                raise RuntimeError("mujoco.batch's rows are not mjSTATE_INTEGRATION rows")
            self._physics = spec_columns(self.model, STATE_SPEC, BATCH_SPEC)
            self._ctrl_columns = spec_columns(self.model, CONTROL_SPEC, BATCH_SPEC)
            # each row's count of bad-state warnings since its reset
            self._warnings = self._batch.warning[:, BAD_STATE_WARNINGS, 1]  # mjWarningStat.number
        else:
            self._data = [mujoco.MjData(self.model) for _ in range(threads)]
            self._models = [self.model] * n_trials
            self._pool = rollout.Rollout(nthread=threads if threads > 1 else 0)
            self._chunk = -(-n_trials // (2 * threads))  # few tasks: little dispatch overhead
            self._trajectory = np.empty((n_trials, self.substeps, nstate))
            self._sensordata = np.empty((n_trials, self.substeps, 0))
            self._control = np.empty((n_trials, self.substeps, self.model.nu))
        self._finite = np.empty((n_trials, nstate), dtype=bool)
        self.step_count = 0  # control steps since the last reset of every trial
        self.steps = np.zeros(n_trials, dtype=np.int64)  # each trial's, since its own reset
        self.outcome = self._new_outcome(n_trials)

    def _new_outcome(self, n: int) -> StepOutcome:
        """Return a StepOutcome of ``n`` trials of this domain (terminal: all False)."""
        return StepOutcome.zeros(
            n,
            target=getattr(self.domain, "has_target", False),
            terminal=getattr(self.domain, "terminates", False),
        )

    def close(self) -> None:
        """Stops the thread pool (the rollout pool, or the batch and its threads)."""
        if self._pool is not None:
            self._pool.close()
            self._pool = None
        self._batch = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def reset(self, initial=None) -> np.ndarray:
        """Put every trial in the domain's initial state (``initial``: the domain's optional
        initial positions); return the discrete states."""
        self.state[...] = 0.0
        self.step_count = 0
        self.steps[...] = 0
        if self._batch is not None:  # mj_resetData of every row: warmstart and controls 0
            self._batch.reset(stage=mujoco.mjtStage.mjSTAGE_NONE.value)
        self.domain.reset(self.state, self.outcome, initial)
        self._check_start(self.state, np.arange(len(self.state)))
        if self.outcome.terminal is not None:
            self.outcome.terminal[...] = False
        return self.outcome.states.copy()

    def reset_trials(self, mask: np.ndarray, initial=None) -> None:
        """Put the trials where ``mask`` (bool [n_trials]) is True in the domain's initial
        state (``initial``: the domain's initial data of exactly those trials, in order, or
        None); refill their rows of ``outcome`` and leave the other trials untouched.

        The domain resets a state array of just those rows (and a StepOutcome of their
        size), which are then put in place (with ``warmstart``, their batch rows get
        ``mj_resetData``): a reset trial goes on bitwise as after a full ``reset`` with the
        same initial data.
        """
        rows = np.flatnonzero(mask)
        if self._batch is not None:
            self._batch.reset(rows, stage=mujoco.mjtStage.mjSTAGE_NONE.value)
        state = np.zeros((len(rows), self.state.shape[1]))
        out = self._new_outcome(len(rows))
        self.domain.reset(state, out, initial)
        self._check_start(state, rows)
        self.state[rows] = state
        for name in ("states", "rewards", "angle", "velocity", "at_target", "terminal"):
            target = getattr(self.outcome, name)
            if target is not None:
                target[rows] = getattr(out, name)
        if self.outcome.terminal is not None:
            self.outcome.terminal[rows] = False
        self.steps[rows] = 0

    def step(self, actions: np.ndarray) -> StepOutcome:
        """Apply ``actions`` (int [n_trials]) for one control period; return the outcome."""
        np.take(self._controls, actions, axis=0, out=self._ctrl)
        if self._batch is not None:
            self._step_batch()
        else:
            self._step_rollout()
        self.step_count += 1
        self.steps += 1
        self._check(self.state)
        self.domain.observe(self.state, actions, self.outcome)
        return self.outcome

    def _step_rollout(self) -> None:
        """One control period of every trial on ``mujoco.rollout`` (solver cold)."""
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

    def _step_batch(self) -> None:
        """One control period of every trial on the batch: the engine's rows and the
        controls go in, each row's warmstart stays, the new FULLPHYSICS rows come out.

        A trial whose step warns (NaN, Inf, > 1e10) is reset by MuJoCo and goes on from
        there; its warning count (zeroed by its reset) makes ``_check`` raise on it."""
        self._rows[:, self._physics] = self.state
        self._rows[:, self._ctrl_columns] = self._ctrl
        self._batch.step(nstep=self.substeps)
        np.take(self._rows, self._physics, axis=1, out=self.state)

    def _check_start(self, state: np.ndarray, trials: np.ndarray) -> None:
        """Refuse a start (rows ``state`` of ``trials``) that holds NaN, Inf or a huge value:
        MuJoCo would reset such a trial inside its first step, which with one physics step
        per control step then looks like a fresh start to ``_check``."""
        ok = _sane(state)
        if not ok.all():
            row = int(np.flatnonzero(~ok)[0])
            raise SimulationDiverged(
                int(trials[row]), 0, f"(its initial state {state[row].tolist()})"
            )

    def _check(self, state: np.ndarray) -> None:
        # rollout stops a trial at MuJoCo's first warning (NaN, Inf or > 1e10), leaving the
        # time short of the period's end, and a diverged trial holds NaN or huge values.
        ok = _sane(state, self._finite)
        expected_time = self.steps * self.control_period  # each trial's since its reset
        ok &= state[:, 0] > expected_time - 0.5 * self._timestep
        if self._batch is not None:
            ok &= ~self._warnings.any(axis=1)
        if not ok.all():
            trial = int(np.flatnonzero(~ok)[0])
            step = int(self.steps[trial])
            raise SimulationDiverged(trial, step, f"(state {state[trial].tolist()})")

    def physics_state(self) -> np.ndarray:
        """Return a copy of the MuJoCo state rows (time, qpos, qvel) of every trial."""
        return self.state.copy()


class DomainEngine(LockstepEngine):
    """The lockstep engine of one domain class, ``DOMAIN``: ``DomainEngine(cfg, n_trials,
    threads=...)`` checks the chunk, builds ``DOMAIN(cfg, n_trials)`` and steps it; it
    keeps ``cfg``.  A domain package's ``LockstepEngine`` is a subclass that names its
    domain (and may add what its studies read of the state)."""

    DOMAIN: type

    def __init__(self, cfg, n_trials: int, *, threads: int = 1):
        check_chunk(n_trials, threads)  # before the domain builds its model
        super().__init__(self.DOMAIN(cfg, n_trials), n_trials, threads=threads)
        self.cfg = cfg


def _sane(state: np.ndarray, finite: np.ndarray | None = None) -> np.ndarray:
    """Return bool [rows]: each state row finite and below MAX_ABS_STATE (``finite``: a
    scratch array of ``state``'s shape, reused on the hot path)."""
    finite = np.isfinite(state, out=finite)
    return finite.all(axis=1) & (np.abs(state[:, 1:]).max(axis=1) < MAX_ABS_STATE)


def open_loop_physics(
    model: mujoco.MjModel,
    substeps: int,
    controls: np.ndarray,
    initial: np.ndarray,
    *,
    threads: int = 1,
    periods_per_call: int = 50,
    warmstart: bool = False,
) -> np.ndarray:
    """Roll out ``controls`` [n, control_steps, nu] open loop from the state rows
    ``initial`` [n, nstate]; return the final state rows.

    The physics-only baseline of the benchmarks: the same model, threads and substeps as
    the engine, but no agent and no per-step Python work (``periods_per_call`` control
    periods per ``mujoco.rollout`` call).  With ``warmstart`` (the engine's for a domain
    with ``warmstart = True``) a ``mujoco.batch.Batch`` steps the trials instead, each
    carrying its solver warmstart across calls: bitwise the engine's trajectories.
    """
    if warmstart:
        return _open_loop_batch(model, substeps, controls, initial, threads, periods_per_call)
    n, steps, nu = controls.shape
    data = [mujoco.MjData(model) for _ in range(threads)]
    nstate = mujoco.mj_stateSize(model, STATE_SPEC)
    state = np.array(initial, dtype=float).reshape(n, nstate)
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


def _open_loop_batch(model, substeps, controls, initial, threads, periods_per_call):
    """``open_loop_physics`` on a ``mujoco.batch.Batch`` (warmstart carried)."""
    n, steps, nu = controls.shape
    sim = batch.Batch(model, n, nthread=threads)
    sim.reset(stage=mujoco.mjtStage.mjSTAGE_NONE.value)
    physics = spec_columns(model, STATE_SPEC, BATCH_SPEC)
    sim.state[:, physics] = np.asarray(initial, dtype=float).reshape(n, len(physics))
    per_call = min(periods_per_call, steps)
    for start in range(0, steps, per_call):
        count = min(per_call, steps - start)
        control = np.repeat(controls[:, start : start + count], substeps, axis=1)
        sim.rollout(count * substeps, control, control_spec=CONTROL_SPEC, record=(STATE_SPEC,))
    return sim.state[:, physics]
