"""Any registered gymnasium environment as a lockstep domain: ``task=gymnasium``.

``task.id`` names the environment (``gymnasium.make(task.id)``); what is declared: the
discrete actions of a continuous action space (``task.actions``), the tabular state
(uniform bins, or declared edges, of chosen observation variables: ``discretise``), the
reward bounds LS-Q and UCB-Q normalise by, what counts as success, the protocol
(``config``).  The trials step in lockstep through gymnasium's own vector API
(``engine``: ``gymnasium.make_vec``), each trial's states, rewards, ``terminated`` and
``truncated`` bitwise a plain loop over ``gymnasium.make(task.id)`` with the same seeds
and actions (``tests/test_gym_task.py``).  See docs/gymnasium.md.
"""

from lsq.gym_task.config import GymTaskConfig
from lsq.registry import TaskSpec

# Its analysis is the shared ``episodic`` one (lsq.registry).
TASK = TaskSpec(
    name="gymnasium",
    schema="lsq.gym_task.config",
    engine="lsq.gym_task.engine",
)

__all__ = ["GymTaskConfig"]
