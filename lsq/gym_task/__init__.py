"""Any registered gymnasium environment as a lockstep domain: ``task=gymnasium``.

``task.id`` names the environment (``gymnasium.make(task.id)``); what is declared: the
discrete actions of a continuous action space (``task.actions``), the tabular state
(uniform bins, or declared edges, of chosen observation variables: ``discretise``), the
reward bounds LS-Q and UCB-Q normalise by, what counts as success, the protocol
(``config``).  The trials step in lockstep through gymnasium's own vector API
(``engine``: ``gymnasium.make_vec``), each trial one environment with one random stream:
its states, rewards, ``terminated`` and ``truncated`` bitwise a plain loop over one
``gymnasium.make(task.id)``, ``reset(seed=s)`` once (s from the trial's INITIAL stream) and
``reset()`` before each later episode, given the same actions (``tests/test_gym_task.py``).
See docs/gymnasium.md.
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
