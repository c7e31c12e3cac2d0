"""The giant-swing domain: a dm_control environment, its discretiser and a lockstep engine.

``load`` and ``posture_targets`` are imported on first use, so that reading the task's
config (``lsq.swing.config``) does not pay for importing dm_control and MuJoCo.
"""

from lsq.swing.config import GiantSwingTaskConfig

__all__ = ["GiantSwingTaskConfig", "load", "posture_targets"]


def __getattr__(name: str):
    if name in ("load", "posture_targets"):
        from lsq.swing import domain

        return getattr(domain, name)
    raise AttributeError(f"module 'lsq.swing' has no attribute {name!r}")
