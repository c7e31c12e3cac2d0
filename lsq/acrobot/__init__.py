"""dm_control's acrobot as a second domain: the suite's model and reward, our protocol.

The model (MJCF), physics and the ``swingup`` / ``swingup_sparse`` rewards are
``dm_control.suite.acrobot``'s as shipped (``domain.get_model_and_assets`` returns the
suite's own).  What is ours: the discrete torques, the tabular state
(``discretise``), the protocol (``config``: episodes from hanging still) and the success
flag.  ``engine.LockstepEngine`` steps it on the shared lockstep engine (``lsq.engine``).
Its calibration is a study, ``lsq.studies.acrobot_calibration``.  See docs/acrobot.md.
"""

from lsq.acrobot.config import AcrobotTaskConfig
from lsq.registry import SUCCESS_SUMMARIES, TaskSpec, goal_analysis

TASK = TaskSpec(
    name="acrobot",
    schema="lsq.acrobot.config",
    engine="lsq.acrobot.engine",
    threaded=True,
    # a negative control of short jobs: scheduled after the long ones
    analyses=(goal_analysis("acrobot", SUCCESS_SUMMARIES, priority=0),),
)

__all__ = ["AcrobotTaskConfig"]
