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
from lsq.registry import GOAL_SUMMARIES, TaskSpec, goal_analysis, robustness_analysis

TASK = TaskSpec(
    name="cartpole",
    schema="lsq.cartpole.config",
    engine="lsq.cartpole.engine",
    threaded=True,
    analyses=(
        goal_analysis("cartpole", GOAL_SUMMARIES),
        robustness_analysis("cartpole_robustness", GOAL_SUMMARIES),
    ),
    deciding={
        "learns_faster": (("cartpole", "learning_curve"),),
        "avoids_stagnant_loops": (("cartpole", "stagnant_loops"), ("cartpole", "first_success")),
    },
)

__all__ = ["CartpoleTaskConfig"]
