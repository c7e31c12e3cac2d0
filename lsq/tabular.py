"""What the tabular domains share below their config, written once: the uniform-grid
discretiser and the engine adapters' common part.

The domain packages (``lsq.swing``, ``lsq.acrobot``, ``lsq.cartpole``, ``lsq.acrobot_v1``,
``lsq.gym_task``) may not import each other (``tests/test_layout.py``), so what their
discretisers and engine adapters do alike lives here, in the low-level layer, and each
domain extends it; their configs extend ``lsq.protocol``'s bases.

The uniform grid (the tabular state).  For ``n`` bins of [low, high],
``interval_bin(x) = min(max(floor((x - low) n / (high - low)), 0), n - 1)``: values outside
fall in the end bins.  An angle on the circle gets ``cyclic_bin(x) = min(floor((x mod
2 pi) n / (2 pi)), n - 1)``; ``angle_bin`` is that of an angle measured from hanging,
wrapped onto [-pi, pi), so that bin 0 starts at the top (-pi).  A rate's sign class is 1
for a non-negative rate and 0 for a negative one.  The state is the mixed-radix index of
the variables' bins, the first the most significant (``grid_state``: bins, then the
rates' sign classes with ``velocity_sign``; ``UniformGrid``: every variable on its
interval, vectorised over [k, n] arrays).  Each function keeps the float operations of
the discretiser it replaced, so a domain's states are bitwise what they were.

The engine adapters.  ``GoalDomain`` is what the learning loop (``lsq.td.learn``) reads
of a domain with a goal region: ``has_target``, the episode table's columns (success
in place of the giant swing's rotations) and the metrics' options (the loop detector's
window and period and the success run, from the config's ``lsq.protocol`` fields).
``SuiteDomain`` is the part of a dm_control suite domain on the lockstep engine
(``lsq.engine``) that does not depend on the robot: the suite's model, one physics step
per control step (the config's control period checked against the model's), one
actuator set by each discrete action, the joints' qpos and qvel columns in the state
rows, the default start (``start``: the joints' positions at rest), the start's state
rows and the open-loop physics baseline of the benchmarks.  A subclass gives the robot:
its model, joints and start, its tabular state and the reward, target and metric angle
that ``reset`` and ``observe`` compute from the state rows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

import mujoco
import numpy as np

from lsq import engine as lockstep
from lsq.engine import STATE_SPEC, state_offsets
from lsq.metrics import GOAL_DROPPED_COLUMNS, GOAL_GREEDY_COLUMNS

# -- the uniform grid ----------------------------------------------------------------------


def velocity_classes(cfg) -> int:
    """Return 2 when the velocities' signs are part of the state (``cfg.velocity_sign``),
    else 1."""
    return 2 if cfg.velocity_sign else 1


def cyclic_bin(x, bins: int) -> np.ndarray:
    """Return the bin in 0 .. bins - 1 of each ``x`` on the circle (taken mod 2 pi)."""
    index = np.floor(np.mod(np.asarray(x, dtype=float), 2 * np.pi) * (bins / (2 * np.pi)))
    return np.minimum(index, bins - 1).astype(np.int64)  # can round up to bins


def angle_bin(angle, bins: int) -> np.ndarray:
    """Return the bin in 0 .. bins - 1 of each angle measured from hanging (unwrapped):
    bin 0 starts at the top (-pi)."""
    return cyclic_bin(np.asarray(angle, dtype=float) + np.pi, bins)


def interval_bin(x, low: float, high: float, bins: int) -> np.ndarray:
    """Return the bin in 0 .. bins - 1 of each ``x`` among ``bins`` uniform bins of
    [low, high] (values outside in the end bins)."""
    index = np.floor((np.asarray(x, dtype=float) - low) * (bins / (high - low)))
    return np.maximum(np.minimum(index, bins - 1), 0).astype(np.int64)


def grid_size(counts: Sequence[int], rates: int = 0, velocity_sign: bool = False) -> int:
    """Return the number of states of ``grid_state``: the product of the bin ``counts``
    times 2 per rate with ``velocity_sign``."""
    return math.prod(counts) * (2 if velocity_sign else 1) ** rates


def grid_state(
    bins: Sequence[np.ndarray],
    counts: Sequence[int],
    rates: Sequence = (),
    velocity_sign: bool = False,
) -> np.ndarray:
    """Return the state index of the variables' ``bins`` (of ``counts`` bins each), the
    first the most significant, followed with ``velocity_sign`` by each of ``rates``'
    sign class (int64, elementwise)."""
    state = bins[0]
    for index, count in zip(bins[1:], counts[1:], strict=True):
        state = state * count + index
    if velocity_sign:
        for rate in rates:
            state = state * 2 + (np.asarray(rate) >= 0)
    return state


class UniformGrid:
    """Maps points [k, n] (one row per variable) to state indices [n]: ``counts[i]``
    uniform bins of ``ranges[i]`` = (low, high) per variable (``interval_bin``), the
    mixed-radix index, the first variable the most significant.

    Precomputes each variable's offset, scale, last bin and place value, so one call is
    a few operations on the [k, n] array.
    """

    def __init__(self, ranges: Sequence[tuple[float, float]], counts: Sequence[int]):
        counts = np.asarray(counts, dtype=np.int64)
        low = np.array([r[0] for r in ranges])
        high = np.array([r[1] for r in ranges])
        self.n_states = int(np.prod(counts))
        self._columns = (low, counts / (high - low), (counts - 1).astype(float))
        self._full: dict[int, tuple[np.ndarray, ...]] = {}
        # place values (n_2 ... n_k, ..., n_k, 1; float: the dot product of small whole
        # numbers is exact)
        self._place = np.append(np.cumprod(counts[::-1])[::-1][1:], 1).astype(float)

    def _constants(self, n: int) -> tuple[np.ndarray, ...]:
        # low, scale, last bin as [k, n] arrays: same-shape operands are numpy's fast path
        if n not in self._full:
            self._full[n] = tuple(np.repeat(c[:, None], n, axis=1) for c in self._columns)
        return self._full[n]

    def __call__(
        self, y: np.ndarray, out: np.ndarray | None = None, scratch=None, rows=None
    ) -> np.ndarray:
        """Return the state index of each column of ``y`` [k, n] (or of one point [k]),
        written into ``out`` (int64 [n]) if given; ``scratch`` (float [k, n]) spares an
        allocation; ``rows`` (which trials the columns are) is ``VariantGrids``' and
        changes nothing here: one grid for every trial."""
        y = np.asarray(y, dtype=float)
        if y.ndim == 1:
            return self(y[:, None])[0]
        low, scale, last = self._constants(y.shape[1])
        index = np.subtract(y, low, out=scratch)
        np.multiply(index, scale, out=index)
        np.floor(index, out=index)
        np.maximum(index, 0.0, out=index)
        np.minimum(index, last, out=index)
        state = self._place @ index
        if out is None:
            return state.astype(np.int64)
        np.copyto(out, state, casting="unsafe")
        return out


class VariantGrids:
    """The tabular state of trials in contiguous groups, each group with a discretiser of
    its own over the same physics: the state variants of one task stacked in one engine
    (``lsq.td.learn.run_chunks``).

    ``grids``: one discretiser per group (``UniformGrid``-like: ``grid(y, out=, scratch=)``
    and ``n_states``); ``sizes``: the trials of each, in order.  Every trial's state is
    its own group's index, so the table a trial's agent holds needs ``n_states``, the
    largest group's; a trial never visits the states above its own grid's.  Elementwise,
    as each grid: a trial's states are the ones its grid gives it alone, bitwise.
    """

    def __init__(self, grids: Sequence, sizes: Sequence[int]):
        if len(grids) != len(sizes) or not grids:
            raise ValueError(f"{len(grids)} grids for {len(sizes)} groups of trials")
        self.grids = list(grids)
        self.bounds = np.cumsum([0, *sizes])
        self.group = np.repeat(np.arange(len(sizes)), sizes)
        self.n_states = max(int(g.n_states) for g in self.grids)

    def __call__(self, y: np.ndarray, out: np.ndarray | None = None, scratch=None, rows=None):
        """Return the state index of each column of ``y`` [k, n] by its trial's grid,
        written into ``out`` (int64 [n]) if given; the columns are every trial in order
        (``rows`` None) or the trials ``rows``."""
        n = y.shape[1]
        out = np.empty(n, dtype=np.int64) if out is None else out
        if rows is None:
            if n != len(self.group):
                raise ValueError(f"{n} columns for {len(self.group)} trials")
            for grid, start, stop in zip(
                self.grids, self.bounds[:-1], self.bounds[1:], strict=True
            ):
                part = None if scratch is None else scratch[:, start:stop]
                grid(y[:, start:stop], out=out[start:stop], scratch=part)
            return out
        group = self.group[np.asarray(rows)]
        for k, grid in enumerate(self.grids):
            at = np.flatnonzero(group == k)
            if at.size:
                out[at] = grid(y[:, at])
        return out


def check_state_variants(base, variants: Sequence, fields: Sequence[str]) -> None:
    """Refuse ``variants`` (task configs) that differ from ``base`` in anything but the
    tabular state's ``fields``: stacked in one engine, they must share its physics."""
    for variant in variants:
        if type(variant) is not type(base):
            raise ValueError(f"a state variant of {base.name!r} is a {type(variant).__name__}")
        for name in base.__dataclass_fields__:
            if name not in fields and getattr(variant, name) != getattr(base, name):
                raise ValueError(
                    f"state variants stacked in one engine differ in task.{name} "
                    f"({getattr(base, name)!r} and {getattr(variant, name)!r}); they may "
                    f"differ only in {', '.join(fields)}"
                )


# -- the engine adapters -------------------------------------------------------------------


class GoalDomain:
    """What the learning loop reads of a domain with a goal region (module docstring);
    the subclass keeps its config as ``cfg``."""

    has_target = True
    # The giant swing's rotation counts and sustained-giant-swing flag mean nothing here;
    # success (lsq.metrics) replaces them.
    dropped_columns = GOAL_DROPPED_COLUMNS
    greedy_columns = GOAL_GREEDY_COLUMNS
    cfg: Any

    def metric_options(self) -> dict:
        """Return the EpisodeAccumulator options: the loop detector's window and period,
        and the success run (``cfg.success_steps``)."""
        return {
            "window": self.cfg.loop_window,
            "max_period": self.cfg.loop_max_period,
            "success_steps": self.cfg.success_steps,
        }


class SuiteDomain(GoalDomain):
    """A dm_control suite domain on the lockstep engine, less its robot (module docstring).

    A subclass sets ``suite`` (the domain's name in messages), ``joints`` (the hinges and
    slides whose qpos and qvel it reads, in the order of ``start``), ``start`` (their
    positions at rest, the default start) and ``model_and_assets`` (the suite's MJCF and
    assets), calls ``super().__init__(cfg, n_trials, controls)`` with the control of
    each discrete action, and sets ``n_states`` and ``n_actions``.
    """

    terminates = False  # the suite's episodes end by the clock only (outcome.terminal None)
    # The bounds of one step's reward (LS-Q and UCB-Q normalise Q by them, lsq.td.agents).
    reward_bounds = (0.0, 1.0)
    suite: ClassVar[str]
    joints: ClassVar[tuple[str, ...]]
    start: ClassVar[tuple[float, ...]]

    @staticmethod
    def model_and_assets() -> tuple:
        """Return the suite's (MJCF, assets)."""
        raise NotImplementedError

    @classmethod
    def build_model(cls, cfg=None) -> mujoco.MjModel:
        """Return the MjModel of the suite's domain (``cfg`` changes nothing of it)."""
        return mujoco.MjModel.from_xml_string(*cls.model_and_assets())

    def __init__(self, cfg, n_trials: int, controls):
        self.cfg = cfg
        self.model = self.build_model(cfg)
        self.substeps = 1  # the suite's Environment: n_sub_steps = 1
        self.control_period = float(self.model.opt.timestep)
        if abs(self.control_period - cfg.control_period) > 1e-12:
            raise ValueError(
                f"the suite's {self.suite} steps {self.control_period} s, the config assumes "
                f"{cfg.control_period} s"
            )
        self.controls = np.asarray(controls, dtype=float).reshape(-1, 1)
        offsets = state_offsets(self.model)
        qpos, qvel = offsets["qpos"], offsets["qvel"]
        self._qpos = [qpos + int(self.model.joint(j).qposadr[0]) for j in self.joints]
        self._qvel = [qvel + int(self.model.joint(j).dofadr[0]) for j in self.joints]
        self.n_trials = n_trials

    @classmethod
    def start_state(cls, model: mujoco.MjModel, n: int) -> np.ndarray:
        """Return ``n`` state rows of the domain at rest at ``start``, at time 0."""
        state = np.zeros((n, mujoco.mj_stateSize(model, STATE_SPEC)))
        qpos = state_offsets(model)["qpos"]
        for k, joint in enumerate(cls.joints):
            state[:, qpos + int(model.joint(joint).qposadr[0])] = cls.start[k]
        return state

    @classmethod
    def open_loop_physics(
        cls, cfg, controls: np.ndarray, *, threads: int = 1, periods_per_call: int = 50
    ) -> np.ndarray:
        """Roll out the actuator's controls ``controls`` [n, control_steps, 1] open loop
        from rest at ``start``, on the engine's stepping method (``warmstart``); return
        the final states (``lsq.engine.open_loop_physics``)."""
        model = cls.build_model(cfg)
        return lockstep.open_loop_physics(
            model,
            1,
            controls,
            cls.start_state(model, controls.shape[0]),
            threads=threads,
            periods_per_call=periods_per_call,
            warmstart=getattr(cls, "warmstart", False),
        )
