"""dm_control's acrobot as a second domain: the suite's model and reward, our protocol.

The model (MJCF), physics and the ``swingup`` / ``swingup_sparse`` rewards are
``dm_control.suite.acrobot``'s as shipped (``domain.get_model_and_assets`` returns the
suite's own).  What is ours: the discrete torques, the tabular state
(``discretise``), the protocol (``config``: episodes from hanging still) and the success
flag.  ``engine.LockstepEngine`` steps it on the shared lockstep engine (``lsq.engine``).
Its calibration is a study, ``lsq.studies.acrobot_calibration``.  See docs/acrobot.md.
"""

from lsq.acrobot.config import AcrobotTaskConfig
from lsq.registry import (
    GOAL_CURVES,
    GOAL_FIGURES,
    GREEDY_GOAL_CURVES,
    SUCCESS_SUMMARIES,
    AnalysisSpec,
    TaskSpec,
)

TASK = TaskSpec(
    name="acrobot",
    schema="lsq.acrobot.config",
    engine="lsq.acrobot.engine",
    threaded=True,
    analyses=(
        AnalysisSpec(
            "acrobot",
            "episode",
            GOAL_CURVES,
            SUCCESS_SUMMARIES,
            False,
            "problem",
            "goal_task",
            sparse_curves=GREEDY_GOAL_CURVES,
            figure_names=GOAL_FIGURES,
            levelled=True,
        ),
    ),
)

__all__ = ["AcrobotTaskConfig"]
