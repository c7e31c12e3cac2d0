"""The giant-swing domain: a dm_control environment, its discretiser and a lockstep engine.

``load`` and ``posture_targets`` are imported on first use, so that reading the task's
config (``lsq.swing.config``) does not pay for importing dm_control and MuJoCo.
"""

from lsq.registry import (
    LEARNING_SUMMARIES,
    LOOP_SUMMARIES,
    AnalysisSpec,
    TaskSpec,
    robustness_analysis,
    sensitivity_analysis,
    tuning_analysis,
)
from lsq.swing.config import GiantSwingTaskConfig

# The giant swing's summaries: the learning ones, its rotations' and the loops'.
SWING_SUMMARIES = (
    *LEARNING_SUMMARIES,
    "first_swing_episode",
    "stagnant_fraction",
    "swinging_at_end",
    "giant_swing_at_end",
    "first_giant_swing_episode",
    *LOOP_SUMMARIES,
)
TASK = TaskSpec(
    name="giant_swing",
    schema="lsq.swing.config",
    engine="lsq.swing.engine",
    threaded=True,
    analyses=(
        AnalysisSpec(
            "swing",
            "episode",
            ("reward", "rotations", "stagnant", "q_change"),
            SWING_SUMMARIES,
            False,
            "problem",
            "swing",
            sparse_curves=("giant_swing", "greedy_stagnant", "greedy_giant_swing"),
            figure_names=(
                "learning_curve",
                "first_swing",
                "stagnant_loops",
                "filmstrip",
                "phase_portrait",
            ),
            per_condition=("motion_{}.gif", "reward_{}.png"),
            trajectories=True,
            levelled=True,
            priority=1,
            calibration="lsq.studies.swing_calibration",
        ),
        sensitivity_analysis("swing_sensitivity", SWING_SUMMARIES, levelled=True),
        tuning_analysis("swing_tuning", SWING_SUMMARIES),
        robustness_analysis("swing_robustness", SWING_SUMMARIES),
    ),
    deciding={
        "learns_faster": (("swing", "learning_curve"),),
        "avoids_stagnant_loops": (("swing", "stagnant_loops"), ("swing", "giant_swing")),
        "needs_no_tuning": (("swing_sensitivity", "sensitivity_final_reward"),),
    },
)

__all__ = ["GiantSwingTaskConfig", "load", "posture_targets"]


def __getattr__(name: str):
    if name in ("load", "posture_targets"):
        from lsq.swing import domain

        return getattr(domain, name)
    raise AttributeError(f"module 'lsq.swing' has no attribute {name!r}")
