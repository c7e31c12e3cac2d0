"""A pumping controller for the acrobot: bang-bang elbow torque from a linear feedback.

    u = +1 if w . phi(state) >= 0 else -1,
    phi = (dq_1, dq_2, sin q_2, sin a, sin(a + q_2), 0.1),   a = q_1 - pi

(a: the upper arm's angle from hanging; the 0.1 a bias).  Feedback on the two angular
velocities pumps energy in (the elbow's power is tau dq_2) and the angle terms phase it.
Spong's energy-based swing-up (tau from (E_top - E) dq_2 with a PD term on q_2, and its
arctan(dq_1) reference for q_2), quantised to the three torques, did not bring the tip
above 1.46 m from the target in the gains tried (docs/acrobot.md); this family did.
``PUMP_WEIGHTS`` is the best of ``search(candidates=2000, seed=1)`` (the closest approach
of the tip to the target from hanging still, in one 1000-step episode):
``python -m lsq.studies.acrobot_calibration --search`` reproduces it.
"""

from __future__ import annotations

import numpy as np

from lsq.acrobot.config import AcrobotTaskConfig

PUMP_WEIGHTS = (-1.179, 1.052, 0.865, -0.72, 0.903, 0.121)


def features(state: np.ndarray) -> np.ndarray:
    """Return phi [n, 6] of the engine's state rows (time, q_1, q_2, dq_1, dq_2)."""
    a, elbow = state[:, 1] - np.pi, state[:, 2]
    return np.stack(
        [
            state[:, 3],
            state[:, 4],
            np.sin(elbow),
            np.sin(a),
            np.sin(a + elbow),
            np.full(len(a), 0.1),
        ],
        axis=1,
    )


def torque_actions(cfg: AcrobotTaskConfig, u: np.ndarray) -> np.ndarray:
    """Return the discrete action whose torque is nearest each continuous ``u``."""
    torques = np.asarray(cfg.torques, dtype=float)
    return np.abs(np.asarray(u)[:, None] - torques[None, :]).argmin(axis=1)


def pump(cfg: AcrobotTaskConfig, state: np.ndarray, weights=PUMP_WEIGHTS) -> np.ndarray:
    """Return the controller's discrete actions for the state rows (``weights`` [6] or
    one row per trial [n, 6])."""
    score = (features(state) * np.asarray(weights, dtype=float)).sum(axis=1)
    return torque_actions(cfg, np.where(score >= 0, 1.0, -1.0))


def search(cfg: AcrobotTaskConfig | None = None, *, candidates: int = 2000, seed: int = 1) -> dict:
    """Return the best of ``candidates`` weight vectors ~ N(0, I) (one engine, one trial
    each, from hanging still, one episode): by the closest approach of the tip to the
    target.  Keys: weights (rounded to 3 decimals, as PUMP_WEIGHTS), min_distance, steps
    at the target, reward; and the fraction of candidates that reached the target."""
    from lsq.acrobot.engine import LockstepEngine

    cfg = cfg or AcrobotTaskConfig()
    weights = np.random.default_rng(seed).normal(size=(candidates, 6))
    closest = np.full(candidates, np.inf)
    at_target = np.zeros(candidates, dtype=np.int64)
    reward = np.zeros(candidates)
    with LockstepEngine(cfg, candidates) as engine:
        engine.reset()
        for _ in range(cfg.episode_steps):
            out = engine.step(pump(cfg, engine.state, weights))
            np.minimum(closest, engine.domain.tip_distance(engine.state), out=closest)
            at_target += out.at_target
            reward += out.rewards
    best = int(np.argmin(closest))
    return {
        "weights": [round(float(w), 3) for w in weights[best]],
        "min_distance": float(closest[best]),
        "steps_at_target": int(at_target[best]),
        "reward": float(reward[best]),
        "reached_fraction": float((at_target > 0).mean()),
        "candidates": candidates,
        "seed": seed,
    }
