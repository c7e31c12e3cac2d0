"""The tabular agents' state: uniform bins of the bar angle, its velocity's sign and speed,
the posture.

State index, for ``n`` bar-angle bins, ``v`` velocity classes (2 with ``velocity_sign``,
else 1), ``k`` speed classes (``len(bar_speed_edges) + 1``) and ``p`` postures (the number
of actions with ``include_posture``, else 1)::

    state = ((angle_bin * v + velocity_class) * k + speed_class) * p + posture

``angle_bin = floor((wrap(angle) + pi) / (2 pi) * n)`` with ``wrap`` onto [-pi, pi), so
bin 0 starts at the top (angle -pi) and, for even ``n``, hanging still (angle 0) lies at
the lower edge of bin ``n / 2``; ``velocity_class`` is 1 for a non-negative bar velocity
and 0 for a negative one; ``speed_class`` is the number of edges of ``bar_speed_edges``
(rad/s, increasing) at or below |bar velocity| (0 .. k - 1: "dynamic information in the
state", Hara et al. 2011); ``posture`` is the last discrete action taken.
"""

from __future__ import annotations

import numpy as np

from lsq import tabular
from lsq.swing.config import GiantSwingTaskConfig


def n_actions(cfg: GiantSwingTaskConfig) -> int:
    """Return the number of discrete posture actions."""
    return len(cfg.shoulder_targets_deg) * len(cfg.hip_targets_deg)


def n_velocity_classes(cfg: GiantSwingTaskConfig) -> int:
    """Return 2 when the velocity's sign is part of the state, else 1."""
    return tabular.velocity_classes(cfg)


def n_speed_classes(cfg: GiantSwingTaskConfig) -> int:
    """Return the number of bar-speed classes (1 when ``bar_speed_edges`` is empty)."""
    return len(cfg.bar_speed_edges) + 1


def n_postures(cfg: GiantSwingTaskConfig) -> int:
    """Return the number of posture values in the state (1 when it is left out)."""
    return n_actions(cfg) if cfg.include_posture else 1


def n_states(cfg: GiantSwingTaskConfig) -> int:
    """Return the number of discrete states."""
    return cfg.bar_angle_bins * n_velocity_classes(cfg) * n_speed_classes(cfg) * n_postures(cfg)


def toe_angle(qpos: np.ndarray, lengths) -> tuple[np.ndarray, np.ndarray]:
    """Return the angle of the bar-to-toe line (0 hanging down, the bar angle's sense) and
    the (u, w) components it is ``atan2`` of, from the joint angles ``qpos`` [..., 3]
    (hands, shoulder, hip) and the link lengths (arms, torso, legs):
    u = sum_k l_k sin(phi_k), w = sum_k l_k cos(phi_k), phi_k = q_1 + ... + q_k."""
    phi = np.cumsum(np.asarray(qpos, dtype=float), axis=-1)
    lengths = np.asarray(lengths, dtype=float)
    u = (lengths * np.sin(phi)).sum(axis=-1)
    w = (lengths * np.cos(phi)).sum(axis=-1)
    return np.arctan2(u, w), (u, w)


def toe_angle_and_rate(qpos: np.ndarray, qvel: np.ndarray, lengths):
    """Return ``toe_angle`` and its d/dt, (w du/dt - u dw/dt) / (u^2 + w^2), with
    du/dt = sum_k l_k cos(phi_k) dphi_k/dt and dw/dt = -sum_k l_k sin(phi_k) dphi_k/dt,
    from one evaluation of the sines and cosines (the engine's per-step path)."""
    phi = np.cumsum(np.asarray(qpos, dtype=float), axis=-1)
    dphi = np.cumsum(np.asarray(qvel, dtype=float), axis=-1)
    lengths = np.asarray(lengths, dtype=float)
    ls, lc = lengths * np.sin(phi), lengths * np.cos(phi)
    u, w = ls.sum(axis=-1), lc.sum(axis=-1)
    du = (lc * dphi).sum(axis=-1)
    dw = -(ls * dphi).sum(axis=-1)
    return np.arctan2(u, w), (w * du - u * dw) / (u * u + w * w)


def toe_angle_rate(qpos: np.ndarray, qvel: np.ndarray, lengths) -> np.ndarray:
    """Return d/dt of ``toe_angle`` (``toe_angle_and_rate``'s second value)."""
    return toe_angle_and_rate(qpos, qvel, lengths)[1]


def angle_bin(cfg: GiantSwingTaskConfig, bar_angle) -> np.ndarray:
    """Return the bar-angle bin in 0 .. bar_angle_bins - 1 of each (unwrapped) angle."""
    # The same float operations as Discretiser, so both give the same bin at bin edges.
    return tabular.angle_bin(bar_angle, cfg.bar_angle_bins)


def discretise(cfg: GiantSwingTaskConfig, bar_angle, bar_velocity, posture) -> np.ndarray:
    """Return the state index of each trial (arrays of equal shape; posture = last action)."""
    state = angle_bin(cfg, bar_angle)
    if cfg.velocity_sign:
        state = state * 2 + (np.asarray(bar_velocity) >= 0)
    if cfg.bar_speed_edges:
        edges = np.asarray(cfg.bar_speed_edges, dtype=float)
        speed = np.searchsorted(edges, np.abs(np.asarray(bar_velocity, dtype=float)), "right")
        state = state * n_speed_classes(cfg) + speed
    if cfg.include_posture:
        state = state * n_actions(cfg) + np.asarray(posture, dtype=np.int64)
    return state


class Discretiser:
    """A preallocated, in-place version of ``discretise`` for the engine's inner loop."""

    def __init__(self, cfg: GiantSwingTaskConfig, n_trials: int):
        self._bins = cfg.bar_angle_bins
        self._velocity_sign = cfg.velocity_sign
        self._postures = n_actions(cfg) if cfg.include_posture else 0
        self._speed_edges = np.asarray(cfg.bar_speed_edges, dtype=float)
        self._speed = np.empty(n_trials, dtype=np.int64)
        self._scratch = np.empty(n_trials)
        self._index = np.empty(n_trials, dtype=np.int64)
        self._flag = np.empty(n_trials, dtype=bool)

    def __call__(self, bar_angle, bar_velocity, posture, out: np.ndarray) -> np.ndarray:
        """Write the state index of each trial into ``out`` (int64) and return it."""
        x = self._scratch
        np.add(bar_angle, np.pi, out=x)
        np.mod(x, 2 * np.pi, out=x)
        np.multiply(x, self._bins / (2 * np.pi), out=x)
        np.floor(x, out=x)
        np.minimum(x, self._bins - 1, out=x)
        out[...] = x
        if self._velocity_sign:
            np.greater_equal(bar_velocity, 0.0, out=self._flag)
            np.multiply(out, 2, out=out)
            np.add(out, self._flag, out=out)
        if len(self._speed_edges):
            np.abs(bar_velocity, out=x)
            self._speed[...] = np.searchsorted(self._speed_edges, x, "right")
            np.multiply(out, len(self._speed_edges) + 1, out=out)
            np.add(out, self._speed, out=out)
        if self._postures:
            np.multiply(out, self._postures, out=out)
            np.add(out, posture, out=out)
        return out
