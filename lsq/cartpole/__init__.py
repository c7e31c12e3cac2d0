"""dm_control's cartpole swing-up as a lockstep domain: the suite's model and reward, our
protocol.

The model (MJCF), physics, the swing-up start and the ``swingup`` reward are
``dm_control.suite.cartpole``'s as shipped (``domain.get_model_and_assets`` returns the
suite's own; ``domain.initial_state`` draws the suite's swing-up start).  What is ours: the
discrete forces, the tabular state (``discretise``), the protocol and the success flag
(``config``).  ``engine.LockstepEngine`` steps it on the shared lockstep engine
(``lsq.engine``).  See docs/cartpole.md.
"""

from lsq.cartpole.config import CartpoleTaskConfig
from lsq.registry import (
    GOAL_CURVES,
    GOAL_FIGURES,
    GOAL_SUMMARIES,
    GREEDY_GOAL_CURVES,
    SPECIFICATION_FIGURES,
    AnalysisSpec,
    TaskSpec,
)

TASK = TaskSpec(
    name="cartpole",
    schema="lsq.cartpole.config",
    engine="lsq.cartpole.engine",
    threaded=True,
    analyses=(
        AnalysisSpec(
            "cartpole",
            "episode",
            GOAL_CURVES,
            GOAL_SUMMARIES,
            False,
            "problem",
            "goal_task",
            sparse_curves=GREEDY_GOAL_CURVES,
            figure_names=GOAL_FIGURES,
            levelled=True,
        ),
        # robustness (lsq.analysis.robustness), paired by trial there
        AnalysisSpec(
            "cartpole_robustness",
            "episode",
            ("reward",),
            GOAL_SUMMARIES,
            True,
            "experiment",
            "robustness",
            figure_names=SPECIFICATION_FIGURES,
        ),
    ),
    deciding={
        "learns_faster": (("cartpole", "learning_curve"),),
        "avoids_stagnant_loops": (("cartpole", "stagnant_loops"), ("cartpole", "first_success")),
    },
)

__all__ = ["CartpoleTaskConfig"]
