"""lsq: the loosely symmetric (LS) model, LS-Q, and the giant-swing replication.

Import what you need from the submodules, e.g. ``from lsq.ls import ls``,
``from lsq.bandits import simulate``, ``from lsq.swing import load``.
"""

import os

# Headless machines have no display: MuJoCo and dm_control render offscreen (EGL) unless
# the user chose a backend.  Both read this when first imported, so it is set here, before
# any domain package imports them (a domain imported before lsq.swing once left the
# renderer on GLFW, which needs a display).
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
