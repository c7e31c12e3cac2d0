"""Per-trial, per-episode metrics of every lockstep domain, vectorised over trials.

The giant swing's loop, rotation and amplitude metrics, and the target metrics of a
domain with a goal; each domain says which of them it keeps (``lsq.td.learn``).  The
module knows no domain: it reads the domain's metric angle (``StepOutcome.angle``).

Definitions (angles are the unwrapped metric angle, the giant swing's bar angle, 0
hanging straight down):

- **Full rotation**: the robot goes from one bottom (an angle 2 pi k) over the top to the
  next bottom (2 pi (k + 1) forward or 2 pi (k - 1) backward).  Passing the top and
  falling back is not a rotation.  Counted from the sampled angles by tracking the last
  bottom passed.
- **First giant swing**: the 0-based step of the episode at whose end the first full
  rotation (either direction) is complete; -1 if none.
- **Maximum swing amplitude**: max over the episode of |angle wrapped onto [-pi, pi)|, in
  [0, pi] (pi: the robot reached the top).
- **Stagnant loop**: over the episode's last ``window`` steps (default 200 = 20 s), the
  executed sequence z_t = state_t * n_actions + action_t is periodic with a short period:
  for some P in 1 .. ``max_period`` (default 50 = 5 s) at least ``min_match`` (default
  0.9) of the window's pairs (z_t, z_{t+P}) are equal, and no full rotation is completed
  during the window.  ``min_match`` below 1 tolerates the occasional exploratory action
  of an epsilon-greedy agent; ``min_match=1`` asks for exact periodicity.  The period
  reported is the smallest such P (0 when there is none).  Episodes shorter than the
  window are never flagged.
- **Giant-swing episode** (``giant_swing``, the sustained giant swing the paper's robot
  learns): over the episode's last quarter (``giant_fraction`` = 0.25 of its steps: 250
  of 1000 steps, 25 s at a 0.1-s control period), the robot rotates continuously in one
  direction: every ``giant_window`` consecutive steps of it (default 100 = 10 s; callers
  pass ``giant_window_steps(control_period)``) contain the completion of at least one
  full rotation, and no full rotation the other way is completed in the quarter.  With
  completion steps c_1 < ... < c_k in the quarter [s, T) this is: c_1 - s < W,
  c_{i+1} - c_i <= W and T - 1 - c_k < W (if the quarter is shorter than W: at least one
  rotation in it).  So at 1000 steps it needs at least 2 rotations in the last 25 s, none
  of them 10 s apart; swinging that stops, or that goes over the top and back, is not.
- **At the target** (domains with a goal region, e.g. the acrobot's tip inside the suite's
  target sphere; callers pass ``at_target`` per step and ``success_steps``):
  ``longest_at_target`` is the longest run of consecutive steps at the target,
  ``first_target_step`` the 0-based step at whose end the target is first reached (-1 if
  never), and the episode is a **success** if ``longest_at_target >= success_steps``.  A
  window with a step at the target is not a stagnant loop (holding the goal is periodic
  too).  Without ``at_target`` these three are None and left out of ``as_dict``.
- **Steps**: the episode's length (``EpisodeMetrics.steps``; a table column of domains
  whose episodes end early).
- **Total reward** and **Q change** (the sum over the episode of whatever per-step size
  of Q-value change the agent passes, e.g. |Delta Q[s, a]|) are plain sums.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

TWO_PI = 2 * np.pi
GIANT_SWING_WINDOW_S = 10.0  # s: a giant swing completes a rotation in every 10 s
GIANT_SWING_FRACTION = 0.25  # of the episode's steps, at its end: where it is judged


# Comparisons (periods x steps x trials) up to which loop_matches compares every period
# at once; more trials compare one period at a time (faster there).
LOOP_VECTOR = 1 << 16


def loop_matches(z: np.ndarray, max_period: int) -> np.ndarray:
    """Return, for each period p = 1 .. ``max_period`` and trial, the share of the steps t
    >= p of the window ``z`` [steps, trials] (oldest first) with z[t] = z[t - p], shape
    [max_period, trials]: the mean of each period's matches, computed either way as a
    count over the same divisor (so exactly equal)."""
    steps, n = z.shape
    back, valid, divisor = loop_offsets(steps, max_period)
    if max_period * steps * n > LOOP_VECTOR:
        counts = np.stack(
            [np.count_nonzero(z[p:] == z[:-p], axis=0) for p in range(1, max_period + 1)]
        )
        return counts / divisor
    zt = np.ascontiguousarray(z.T)  # [trials, steps]
    counts = ((zt[:, back] == zt[:, None, :]) & valid).sum(axis=2)  # [trials, periods]
    return counts.T / divisor


@functools.cache
def loop_offsets(steps: int, max_period: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return loop_matches' step t - p [periods, steps] (0 where t < p), whether t >= p
    [periods, steps] and each period's number of steps t >= p [periods, 1] (read-only)."""
    periods = np.arange(1, max_period + 1)[:, None]
    back = np.arange(steps)[None, :] - periods
    arrays = (np.maximum(back, 0), back >= 0, steps - periods)
    for array in arrays:
        array.flags.writeable = False
    return arrays


def wrap_angle(angle):
    """Return the angle wrapped onto [-pi, pi)."""
    return np.mod(np.asarray(angle) + np.pi, 2 * np.pi) - np.pi


# A domain with a goal region instead of a bar to swing round (dm_control's acrobot, the
# cartpole, Acrobot-v1): the rotation counts and the sustained-giant-swing flag mean
# nothing there, success (the goal reached) replaces them; its greedy evaluation columns.
GOAL_DROPPED_COLUMNS = (
    "forward_rotations",
    "backward_rotations",
    "rotations",
    "first_swing_step",
    "giant_swing",
)
GOAL_GREEDY_COLUMNS = {
    "greedy_reward": "total_reward",
    "greedy_stagnant": "stagnant",
    "greedy_success": "success",
    "greedy_loop_period": "loop_period",
}


def giant_window_steps(control_period: float) -> int:
    """Return the giant-swing window (GIANT_SWING_WINDOW_S) in control steps."""
    return max(1, round(GIANT_SWING_WINDOW_S / control_period))


@dataclass
class EpisodeMetrics:
    """One episode's metrics, each an array over trials."""

    total_reward: np.ndarray  # float
    forward_rotations: np.ndarray  # int
    backward_rotations: np.ndarray  # int
    rotations: np.ndarray  # int, forward + backward
    max_amplitude: np.ndarray  # float rad in [0, pi]
    first_swing_step: np.ndarray  # int, -1 if no rotation
    stagnant: np.ndarray  # bool
    giant_swing: np.ndarray  # bool, a sustained one-way rotation over the last quarter
    loop_period: np.ndarray  # int, 0 if not periodic
    loop_match: np.ndarray  # float, best fraction of matching pairs over P
    q_change: np.ndarray  # float
    steps: np.ndarray  # int, the steps of the episode so far (its length at its end)
    success: np.ndarray | None = None  # bool, longest_at_target >= success_steps
    longest_at_target: np.ndarray | None = None  # int, longest run of steps at the target
    first_target_step: np.ndarray | None = None  # int, -1 if the target was never reached

    def as_dict(self) -> dict[str, np.ndarray]:
        """Return the metrics as a dict of arrays (for a DataFrame; None ones left out)."""
        return {k: v for k, v in self.__dict__.items() if k != "steps" and v is not None}


class EpisodeAccumulator:
    """Accumulates episode metrics step by step for ``n_trials`` trials in lockstep.

    Use::

        acc = EpisodeAccumulator(n_trials, n_actions)
        acc.reset()                          # at every episode start (robot hanging still)
        for t in range(episode_steps):
            a = agent.act(s)
            outcome = engine.step(a)
            acc.update(s, a, outcome.rewards, outcome.bar_angle, q_change=dq)
            s = outcome.states
        metrics = acc.result()               # EpisodeMetrics, arrays [n_trials]

    ``update(states, actions, rewards, bar_angle, q_change=None, at_target=None)``:
    ``states`` are the states the ``actions`` were chosen in, ``rewards``, ``bar_angle``
    (the domain's metric angle, unwrapped) and ``at_target`` (bool, with ``success_steps``)
    what followed; all [n_trials].  ``reset(bar_angle=0)`` starts an episode from the given
    angle.  Trials may run episodes of their own lengths: ``reset``, ``update`` and
    ``result`` take ``rows`` (indices or a bool mask) to act on those trials only, each
    trial counting its own steps; a trial's metrics do not depend on the others'.  Cost
    per update is a few vector operations (whole rows while every trial is at the same
    step); memory is ``window`` x n_trials.
    """

    def __init__(
        self,
        n_trials: int,
        n_actions: int,
        *,
        window: int = 200,
        max_period: int = 50,
        min_match: float = 0.9,
        giant_window: int = 100,
        giant_fraction: float = GIANT_SWING_FRACTION,
        success_steps: int | None = None,
    ):
        if giant_window < 1 or not 0.0 < giant_fraction <= 1.0:
            raise ValueError(
                f"need giant_window >= 1 and giant_fraction in (0, 1], got {giant_window}, "
                f"{giant_fraction}"
            )
        if not 1 <= max_period <= window // 2:
            raise ValueError(f"need 1 <= max_period <= window / 2, got {max_period}, {window}")
        if not 0.0 < min_match <= 1.0:
            raise ValueError(f"min_match must be in (0, 1], got {min_match}")
        self.n_trials = n_trials
        self.n_actions = n_actions
        self.window = window
        self.max_period = max_period
        self.min_match = min_match
        self.giant_window = giant_window
        self.giant_fraction = giant_fraction
        if success_steps is not None and success_steps < 1:
            raise ValueError(f"need success_steps >= 1, got {success_steps}")
        self.success_steps = success_steps
        # Cumulative forward / backward rotations after every step (grown as needed).
        self._log = np.zeros((2, 1024, n_trials), dtype=np.int64)
        self._pairs = np.zeros((window, n_trials), dtype=np.int64)
        self._rotation_log = np.zeros((window, n_trials), dtype=np.int64)
        self.reset()

    def _rows(self, rows) -> np.ndarray:
        """Return ``rows`` (indices or a bool mask [n_trials]) as trial indices."""
        rows = np.asarray(rows)
        return np.flatnonzero(rows) if rows.dtype == bool else rows.astype(np.int64)

    def reset(self, bar_angle: np.ndarray | float = 0.0, rows=None) -> None:
        """Start a new episode with the robot at ``bar_angle`` (default hanging still), of
        every trial, or of the trials ``rows`` only (indices or a bool mask; ``bar_angle``
        then of those trials, in order)."""
        if rows is None:
            n = self.n_trials
            angle = np.broadcast_to(np.asarray(bar_angle, dtype=float), (n,))
            self._cell = np.floor(angle / TWO_PI).astype(np.int64)
            self._last_bottom = np.round(angle / TWO_PI).astype(np.int64)
            self._forward = np.zeros(n, dtype=np.int64)
            self._backward = np.zeros(n, dtype=np.int64)
            self._amplitude = np.abs(wrap_angle(angle)).astype(float)
            self._first = np.full(n, -1, dtype=np.int64)
            self._reward = np.zeros(n)
            self._q_change = np.zeros(n)
            self._rotations_before_window = np.zeros(n, dtype=np.int64)
            self._run = np.zeros(n, dtype=np.int64)
            self._longest = np.zeros(n, dtype=np.int64)
            self._first_target = np.full(n, -1, dtype=np.int64)
            self._last_target = np.full(n, -1, dtype=np.int64)
            self._t = np.zeros(n, dtype=np.int64)  # each trial's steps in its episode
            self._aligned = True  # every trial at the same step: whole-row operations
            return
        rows = self._rows(rows)
        angle = np.broadcast_to(np.asarray(bar_angle, dtype=float), rows.shape)
        self._cell[rows] = np.floor(angle / TWO_PI).astype(np.int64)
        self._last_bottom[rows] = np.round(angle / TWO_PI).astype(np.int64)
        self._amplitude[rows] = np.abs(wrap_angle(angle))
        for name in ("_forward", "_backward", "_reward", "_q_change",
                     "_rotations_before_window", "_run", "_longest", "_t"):  # fmt: skip
            getattr(self, name)[rows] = 0
        for name in ("_first", "_first_target", "_last_target"):
            getattr(self, name)[rows] = -1
        self._aligned = bool((self._t == self._t[0]).all())

    def update(
        self, states, actions, rewards, bar_angle, q_change=None, at_target=None, rows=None
    ) -> None:
        """Record one control step of every trial, or of the trials ``rows`` only (indices
        or a bool mask; the arrays then of those trials, in order; see the class docstring)."""
        if rows is None and self._aligned:
            self._update_all(states, actions, rewards, bar_angle, q_change, at_target)
            return
        ix = np.arange(self.n_trials) if rows is None else self._rows(rows)
        t = self._t[ix]
        if self.success_steps is not None:
            hit = np.asarray(at_target, dtype=bool)
            run = np.where(hit, self._run[ix] + 1, 0)
            self._run[ix] = run
            self._longest[ix] = np.maximum(self._longest[ix], run)
            first_target = self._first_target[ix]
            self._first_target[ix] = np.where((first_target < 0) & hit, t, first_target)
            self._last_target[ix] = np.where(hit, t, self._last_target[ix])
        cell = np.floor(np.asarray(bar_angle) / TWO_PI).astype(np.int64)
        old = self._cell[ix]
        up = cell > old
        down = cell < old
        if up.any() or down.any():
            last_bottom = self._last_bottom[ix]
            forward = np.where(up, cell - old - (last_bottom == old + 1), 0)
            backward = np.where(down, old - cell - (last_bottom == old), 0)
            self._forward[ix] += forward
            self._backward[ix] += backward
            self._last_bottom[ix] = np.where(up, cell, np.where(down, cell + 1, last_bottom))
            first = self._first[ix]
            self._first[ix] = np.where((first < 0) & ((forward + backward) > 0), t, first)
        self._cell[ix] = cell
        self._amplitude[ix] = np.maximum(self._amplitude[ix], np.abs(wrap_angle(bar_angle)))
        self._reward[ix] += rewards
        if q_change is not None:
            self._q_change[ix] += q_change
        slot = t % self.window
        before = self._rotations_before_window[ix]
        self._rotations_before_window[ix] = np.where(
            t >= self.window, self._rotation_log[slot, ix], before
        )
        self._pairs[slot, ix] = np.asarray(states, dtype=np.int64) * self.n_actions + actions
        self._rotation_log[slot, ix] = self._forward[ix] + self._backward[ix]
        if np.max(t) >= self._log.shape[1]:
            self._log = np.concatenate([self._log, np.zeros_like(self._log)], axis=1)
        self._log[0, t, ix] = self._forward[ix]
        self._log[1, t, ix] = self._backward[ix]
        self._t[ix] += 1
        self._aligned = bool((self._t == self._t[0]).all())

    def _update_all(self, states, actions, rewards, bar_angle, q_change, at_target) -> None:
        """``update`` of every trial, all at the same step ``t``: whole-row operations."""
        t = int(self._t[0])
        if self.success_steps is not None:
            hit = np.asarray(at_target, dtype=bool)
            self._run = np.where(hit, self._run + 1, 0)
            np.maximum(self._longest, self._run, out=self._longest)
            self._first_target[(self._first_target < 0) & hit] = t
            self._last_target[hit] = t
        cell = np.floor(np.asarray(bar_angle) / TWO_PI).astype(np.int64)
        old = self._cell
        up = cell > old
        down = cell < old
        if up.any() or down.any():
            forward = np.where(up, cell - old - (self._last_bottom == old + 1), 0)
            backward = np.where(down, old - cell - (self._last_bottom == old), 0)
            self._forward += forward
            self._backward += backward
            self._last_bottom = np.where(up, cell, np.where(down, cell + 1, self._last_bottom))
            new_swing = (self._first < 0) & ((forward + backward) > 0)
            self._first[new_swing] = t
        self._cell = cell
        np.maximum(self._amplitude, np.abs(wrap_angle(bar_angle)), out=self._amplitude)
        self._reward += rewards
        if q_change is not None:
            self._q_change += q_change
        slot = t % self.window
        if t >= self.window:
            self._rotations_before_window = self._rotation_log[slot].copy()
        self._pairs[slot] = np.asarray(states, dtype=np.int64) * self.n_actions + actions
        self._rotation_log[slot] = self._forward + self._backward
        if t == self._log.shape[1]:
            self._log = np.concatenate([self._log, np.zeros_like(self._log)], axis=1)
        self._log[0, t] = self._forward
        self._log[1, t] = self._backward
        self._t += 1

    def result(self, rows=None) -> EpisodeMetrics:
        """Return the metrics of the episode so far of every trial, or of the trials
        ``rows`` only (indices or a bool mask; arrays in their order)."""
        rows = np.arange(self.n_trials) if rows is None else self._rows(rows)
        steps = self._t[rows]
        parts = [self._result(rows[steps == t], int(t)) for t in np.unique(steps)]
        if len(parts) == 1:
            return parts[0]
        # Trials at different steps: each group's metrics, put back in the order of rows.
        order = np.argsort(np.concatenate([np.flatnonzero(steps == t) for t in np.unique(steps)]))
        fields = {}
        for name, first in parts[0].__dict__.items():
            if first is not None:
                fields[name] = np.concatenate([p.__dict__[name] for p in parts])[order]
        return EpisodeMetrics(**fields)

    def _result(self, cols: np.ndarray, steps: int) -> EpisodeMetrics:
        """Return the metrics of the trials ``cols``, all ``steps`` steps into their episode."""
        n = len(cols)
        rotations = self._forward[cols] + self._backward[cols]
        period = np.zeros(n, dtype=np.int64)
        best = np.zeros(n)
        stagnant = np.zeros(n, dtype=bool)
        if steps >= self.window:
            start = steps % self.window
            z = np.roll(self._pairs[:, cols], -start, axis=0)  # oldest first
            match = loop_matches(z, self.max_period)
            best = match.max(axis=0)
            found = match >= self.min_match
            period = np.where(found.any(axis=0), np.argmax(found, axis=0) + 1, 0)
            rotated = rotations > self._rotations_before_window[cols]
            stagnant = (period > 0) & ~rotated
            if self.success_steps is not None:  # the target reached in the window
                stagnant &= self._last_target[cols] < steps - self.window
        return EpisodeMetrics(
            total_reward=self._reward[cols],
            forward_rotations=self._forward[cols],
            backward_rotations=self._backward[cols],
            rotations=rotations,
            max_amplitude=self._amplitude[cols],
            first_swing_step=self._first[cols],
            stagnant=stagnant,
            giant_swing=self._giant_swing(cols, steps),
            loop_period=period,
            loop_match=best,
            q_change=self._q_change[cols],
            steps=np.full(n, steps, dtype=np.int64),
            **self._target_metrics(cols),
        )

    def _target_metrics(self, cols: np.ndarray) -> dict[str, np.ndarray]:
        """Return success, longest_at_target and first_target_step (empty without a target)."""
        if self.success_steps is None:
            return {}
        return {
            "success": self._longest[cols] >= self.success_steps,
            "longest_at_target": self._longest[cols],
            "first_target_step": self._first_target[cols],
        }

    def _giant_swing(self, cols: np.ndarray, steps: int) -> np.ndarray:
        """Return the giant-swing flag of the trials ``cols`` ``steps`` steps into their
        episode (module docstring)."""
        window = self.giant_window
        length = int(steps * self.giant_fraction)
        if length < 1:
            return np.zeros(len(cols), dtype=bool)
        start = steps - length
        log = self._log[:, :steps, cols]
        before = log[:, start - 1] if start > 0 else np.zeros((2, len(cols)), np.int64)
        forward, backward = log[:, steps - 1] - before
        one_way = (forward > 0) != (backward > 0)
        if length < window:
            return one_way
        total = log[0] + log[1]  # [steps, n]
        completed = np.diff(total, axis=0, prepend=0) > 0
        index = np.arange(steps)[:, None]
        last = np.maximum.accumulate(np.where(completed, index, -window - 1), axis=0)
        # every window [t - W + 1, t] inside the quarter holds a completion
        ends = slice(start + window - 1, steps)
        covered = (index[ends] - last[ends] <= window - 1).all(axis=0)
        return one_way & covered


def count_rotations(bar_angle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return (forward, backward) full rotations of trajectories ``bar_angle`` [steps, n].

    The trajectories start from hanging still (angle 0) before their first sample.
    """
    bar_angle = np.asarray(bar_angle, dtype=float)
    acc = EpisodeAccumulator(bar_angle.shape[1], 1, window=2, max_period=1)
    zeros = np.zeros(bar_angle.shape[1], dtype=np.int64)
    for angle in bar_angle:
        acc.update(zeros, zeros, 0.0, angle)
    return acc._forward.copy(), acc._backward.copy()


def episode_metrics(states, actions, rewards, bar_angle, **kwargs) -> EpisodeMetrics:
    """Return the metrics of whole episodes given as arrays [steps, n_trials].

    ``kwargs`` are EpisodeAccumulator's (``n_actions`` required; window, max_period,
    min_match optional).
    """
    n_actions = kwargs.pop("n_actions")
    states = np.asarray(states)
    acc = EpisodeAccumulator(states.shape[1], n_actions, **kwargs)
    for t in range(states.shape[0]):
        acc.update(states[t], actions[t], rewards[t], bar_angle[t])
    return acc.result()
