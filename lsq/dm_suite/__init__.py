"""Any dm_control suite task as a lockstep domain: ``task=dm_suite``.

``task.domain`` and ``task.task`` name it (``dm_control.suite.load(domain, task)``): its
model, physics, start, reward, termination and time limit are the suite's as installed.
What is declared: the discrete actions (values of its action spec), the tabular state
(uniform bins of chosen observation components over declared bounds: ``discretise``), the
reward bounds LS-Q and UCB-Q normalise by, what counts as success (a reward threshold),
the protocol (``config``).  The trials are the suite's own environments, one per trial,
stepped in turn (``engine``): each episode bitwise ``suite.load(domain, task,
task_kwargs={"random": seed})`` reset and given the same actions
(``tests/test_dm_suite.py``).  See docs/dm_suite.md.
"""

from lsq.dm_suite.config import DmSuiteTaskConfig
from lsq.registry import GOAL_SUMMARIES, TaskSpec, goal_analysis

TASK = TaskSpec(
    name="dm_suite",
    schema="lsq.dm_suite.config",
    engine="lsq.dm_suite.engine",
    analyses=(
        # a suite task whose episodes run to the time limit (every suite task but lqr's):
        # the learning curve is the reward per episode (a task that terminates early may
        # take the shared ``episodic``, steps per episode)
        goal_analysis("dm_suite", GOAL_SUMMARIES),
    ),
)

__all__ = ["DmSuiteTaskConfig"]
