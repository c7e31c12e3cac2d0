"""Gymnasium's Acrobot-v1 (Sutton and Barto's acrobot) as a lockstep domain: numpy, no MuJoCo.

The dynamics, reward, termination and start are ``gymnasium.make("Acrobot-v1")``'s as
shipped (``gymnasium/envs/classic_control/acrobot.py``), reproduced vectorised over
trials in ``dynamics`` (RK4 over one 0.2-s step, the "book" equations) and checked bit
for bit against gymnasium in ``tests/test_acrobot_v1.py``.  What is ours: the tabular
state (``discretise``), the protocol (``config``) and the engine around it (``engine``).
See docs/acrobot_v1.md.
"""

from lsq.acrobot_v1.config import AcrobotV1TaskConfig
from lsq.registry import EPISODIC_SUMMARIES, TaskSpec, robustness_analysis

# Its main experiment's analysis is the shared ``episodic`` one (lsq.registry).
TASK = TaskSpec(
    name="acrobot_v1",
    schema="lsq.acrobot_v1.config",
    engine="lsq.acrobot_v1.engine",
    analyses=(
        robustness_analysis(
            "acrobot_v1_robustness", EPISODIC_SUMMARIES, curves=("steps", "reward")
        ),
    ),
)

__all__ = ["AcrobotV1TaskConfig"]
