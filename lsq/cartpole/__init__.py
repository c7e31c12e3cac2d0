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

__all__ = ["CartpoleTaskConfig"]
